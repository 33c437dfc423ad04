<scene version="3.0.0">
	<default name="integrator" value="path" />
	<default name="spp" value="64" />
	<default name="resy" value="1024" />
	<default name="resx" value="1024" />
	<default name="max_depth" value="65" />
	<integrator type="$integrator">
		<integer name="max_depth" value="$max_depth" />
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="19.5" />
		<transform name="to_world">
			<matrix value="-1 0 0 0 0 1 0 1 0 0 -1 6.8 0 0 0 1" />
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp" />
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$resx" />
			<integer name="height" value="$resy" />
			<string name="file_format" value="openexr" />
			<string name="pixel_format" value="rgb" />
			<rfilter type="box" />
		</film>
	</sensor>
	<!-- <bsdf type="diffuse" id="LeftWallBSDF">
		<rgb name="reflectance" value="0.63, 0.065, 0.05" />
	</bsdf> -->
	<bsdf type="roughconductor" id="RightWallBSDF">
		<texture name="alpha" type="bitmap">
			<string name="filename" value="textures/blockMap.exr" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<string name="distribution" value="ggx" />
		<rgb name="specular_reflectance" value="1, 1, 1" />
		<rgb name="eta" value="1.65746, 0.880369, 0.521229" />
		<rgb name="k" value="9.22387, 6.26952, 4.837" />
	</bsdf>
	<bsdf type="diffuse" id="LeftWallBSDF">
		<!-- <rgb name="reflectance" value="0.14, 0.45, 0.091" /> -->
		<texture name="reflectance" type="bitmap">
			<string name="filename" value="textures/PersistMemory.jpeg" />
			<string name="filter_type" value="bilinear" />
		</texture>
	</bsdf>
	<bsdf type="diffuse" id="FloorBSDF">
		<!-- <rgb name="reflectance" value="0.725, 0.71, 0.68" /> -->
		<texture name="reflectance" type="checkerboard">
			<rgb name="color1" value="0.63, 0.065, 0.05" />
			<rgb name="color0" value="0.14, 0.45, 0.091" />
			<transform name="to_uv">
				<scale x="2.000000" y="2.000000" />
			</transform>
		</texture>
	</bsdf>
	<bsdf type="diffuse" id="CeilingBSDF">
		<rgb name="reflectance" value="0.725, 0.71, 0.68" />
	</bsdf>
	<bsdf type="diffuse" id="BackWallBSDF">
		<!-- <rgb name="reflectance" value="0.725, 0.71, 0.68" /> -->
		<texture name="reflectance" type="bitmap">
			<string name="filename" value="textures/knotsCut.jpg" />
			<string name="filter_type" value="bilinear" />
		</texture>
	</bsdf>
	<bsdf type="diffuse" id="ShortBoxBSDF">
		<rgb name="reflectance" value="0.725, 0.71, 0.68" />
	</bsdf>
	<bsdf type="diffuse" id="TallBoxBSDF">
		<rgb name="reflectance" value="0.725, 0.71, 0.68" />
	</bsdf>
	<bsdf type="twosided" id="LightBSDF">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0, 0, 0" />
		</bsdf>
	</bsdf>
	<bsdf type="roughplastic" id="BunnyBSDF">
		<float name="alpha" value="0.01" />
		<string name="distribution" value="ggx" />
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
		<boolean name="nonlinear" value="true" />
		<rgb name="diffuse_reflectance" value="0, 0.2, 0.8" />
	</bsdf>
	<bsdf type="roughplastic" id="DragonBSDF">
		<float name="alpha" value="0.01" />
		<string name="distribution" value="ggx" />
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
		<boolean name="nonlinear" value="true" />
		<rgb name="diffuse_reflectance" value="1, 0, 0" />
	</bsdf>
	<shape type="rectangle" id="Floor">
		<transform name="to_world">
			<matrix value="-4.37114e-008 1 4.37114e-008 0 0 -8.74228e-008 2 0 1 4.37114e-008 1.91069e-015 0 0 0 0 1" />
		</transform>
		<ref id="FloorBSDF" />
	</shape>
	<shape type="rectangle" id="Ceiling">
		<transform name="to_world">
			<matrix value="-1 7.64274e-015 -1.74846e-007 0 8.74228e-008 8.74228e-008 -2 2 0 -1 -4.37114e-008 0 0 0 0 1" />
		</transform>
		<ref id="CeilingBSDF" />
	</shape>
	<shape type="rectangle" id="BackWall">
		<transform name="to_world">
			<matrix value="1 0 0 0 0 -1 0 1 0 0 -2 -1 0 0 0 1" />
		</transform>
		<boolean name="flip_normals" value="true"/>
		<ref id="BackWallBSDF" />
	</shape>
	<shape type="rectangle" id="RightWall">
		<transform name="to_world">
			<matrix value="0 0 1 1 0 -1 0 1 1 0 0 0 0 0 0 1" />
		</transform>
		<boolean name="flip_normals" value="true"/>
		<ref id="RightWallBSDF" />
	</shape>
	<shape type="rectangle" id="LeftWall">
		<transform name="to_world">
			<matrix value="0 0 -2 -1 0 -1 0 1 -1 0 0 0 0 0 0 1" />
		</transform>
		<boolean name="flip_normals" value="true"/>
		<ref id="LeftWallBSDF" />
	</shape>
	<shape type="cube" id="ShortBox">
		<transform name="to_world">
			<matrix value="0.0851643 0.289542 0 0.328631 0 0 -0.2 0.2 -0.284951 0.0865363 0 0.374592 0 0 0 1" />
		</transform>
		<ref id="ShortBoxBSDF" />
	</shape>
	<shape type="cube" id="TallBox">
		<transform name="to_world">
			<matrix value="0.286776 0.1 0 -0.335439 0 0 -0.3 0.3 -0.1 0.282266 0 -0.291415 0 0 0 1" />
		</transform>
		<ref id="TallBoxBSDF" />
	</shape>
	<shape type="rectangle" id="Light">
		<transform name="to_world">
			<matrix value="0.235 -1.66103e-008 -7.80685e-009 -0.005 -2.05444e-008 3.90343e-009 -0.0893 1.98 2.05444e-008 0.19 8.30516e-009 -0.03 0 0 0 1" />
		</transform>
		<ref id="LightBSDF" />
		<emitter type="area">
			<rgb name="radiance" value="85, 60, 20" />
		</emitter>
	</shape>
	<shape type="ply" id="Bunny">
		<string name="filename" value="models/bun_zipper.ply" />
		<transform name="to_world">
			<matrix value="0.3 0 0 -0.3 0 0.3 0 0.6 0 0 0.3 -0.3 0 0 0 1" />
		</transform>
		<ref id="BunnyBSDF" />
	</shape>
	<shape type="ply" id="Dragon">
		<string name="filename" value="models/dragon_vrip.ply" />
		<transform name="to_world">
			<matrix value="3 0 0 0.3 0 3 0 0.25 0 0 3 0.35 0 0 0 1" />
		</transform>
		<ref id="DragonBSDF" />
	</shape>
</scene>
