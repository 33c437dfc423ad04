<scene version="3.0.0">
	<default name="integrator" value="path" />
	<default name="spp" value="64" />
	<default name="resy" value="1024" />
	<default name="resx" value="1024" />
	<default name="max_depth" value="17" />
	<integrator type="$integrator">
		<integer name="max_depth" value="$max_depth" />
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="55" />
		<transform name="to_world">
			<matrix value="-0.659198 0.0116337 -0.751879 0.00724053 0 0.99988 0.015471 0.912405 0.751969 0.0101985 -0.659119 -0.227584 0 0 0 1" />
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp" />
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$resx" />
			<integer name="height" value="$resy" />
			<string name="file_format" value="openexr" />
			<string name="pixel_format" value="rgb" />
			<rfilter type="tent" />
		</film>
	</sensor>
	<bsdf type="mask" id="RugBSDF">
		<texture name="opacity" type="bitmap">
			<string name="filename" value="textures/rug_mask.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<texture name="reflectance" type="bitmap">
					<string name="filename" value="textures/rug.png" />
					<string name="filter_type" value="bilinear" />
				</texture>
			</bsdf>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="MirrorBSDF">
		<bsdf type="conductor">
			<string name="material" value="none" />
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="StainlessSmoothBSDF">
		<bsdf type="conductor">
			<rgb name="specular_reflectance" value="1, 1, 1" />
			<rgb name="eta" value="1.65746, 0.880369, 0.521229" />
			<rgb name="k" value="9.22387, 6.26952, 4.837" />
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="BathtubeBSDF">
		<bsdf type="plastic">
			<float name="int_ior" value="1.5" />
			<float name="ext_ior" value="1" />
			<boolean name="nonlinear" value="true" />
			<rgb name="diffuse_reflectance" value="0.612066, 0.612066, 0.612066" />
		</bsdf>
	</bsdf>
	<bsdf type="bumpmap">
		<texture name="map" type="bitmap">
			<string name="filename" value="textures/floor_tiles.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<bsdf type="twosided" id="FloorBSDF">
			<bsdf type="roughplastic">
				<float name="alpha" value="0.2" />
				<string name="distribution" value="ggx" />
				<float name="int_ior" value="1.5" />
				<float name="ext_ior" value="1" />
				<boolean name="nonlinear" value="true" />
				<texture name="diffuse_reflectance" type="bitmap">
					<string name="filename" value="textures/floor_tiles.png" />
					<string name="filter_type" value="bilinear" />
				</texture>
			</bsdf>
		</bsdf>
	</bsdf>
	<bsdf type="thindielectric" id="BulbGlassBSDF">
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
	</bsdf>
	<bsdf type="twosided" id="LightBSDF">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0, 0, 0" />
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="GoldBSDF">
		<bsdf type="roughconductor">
			<float name="alpha" value="0.1" />
			<string name="distribution" value="ggx" />
			<rgb name="specular_reflectance" value="1, 1, 1" />
			<rgb name="eta" value="1.64847, 1.15045, 1.37978" />
			<rgb name="k" value="3.36846, 1.94349, 1.10201" />
		</bsdf>
	</bsdf>
	<bsdf type="bumpmap">
		<texture name="map" type="bitmap">
			<string name="filename" value="textures/foam_bump.jpg" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<bsdf type="twosided" id="FoamBSDF">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0.531049, 0.531049, 0.531049" />
			</bsdf>
		</bsdf>
	</bsdf>
	<shape type="ply" id="StainlessSmooth_0001">
		<string name="filename" value="merged_meshes/StainlessSmooth.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="StainlessSmoothBSDF" />
	</shape>
	<shape type="ply" id="Foam">
		<string name="filename" value="merged_meshes/Foam.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="FoamBSDF" />
	</shape>
	<shape type="ply" id="Light_0001">
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="LightBSDF" />
		<emitter type="area">
			<rgb name="radiance" value="30, 30, 30" />
		</emitter>
	<string name="filename" value="merged_meshes/Light.ply" /></shape>
	<shape type="ply" id="BulbGlass_0001">
		<string name="filename" value="merged_meshes/BulbGlass.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="BulbGlassBSDF" />
	</shape>
	<shape type="ply" id="Mirror">
		<string name="filename" value="merged_meshes/Mirror.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<boolean name="face_normals" value="true" />
		<ref id="MirrorBSDF" />
	</shape>
	<shape type="ply" id="Rug">
		<string name="filename" value="merged_meshes/Rug.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="RugBSDF" />
	</shape>
	<shape type="ply" id="Gold_0001">
		<string name="filename" value="merged_meshes/Gold.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="GoldBSDF" />
	</shape>
</scene>
