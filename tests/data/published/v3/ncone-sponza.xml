<scene version="3.0.0">
	<default name="integrator" value="path" />
	<default name="spp" value="64" />
	<default name="resy" value="720" />
	<default name="resx" value="1280" />
	<default name="max_depth" value="16" />
	<integrator type="$integrator">
		<integer name="max_depth" value="$max_depth" />
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="90" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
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
	<bsdf type="diffuse" id="roofBSDF">
		<texture name="reflectance" type="bitmap">
			<string name="filename" value="textures/sponza_roof_diff.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
	</bsdf>
	<shape type="obj" id="roof">
		<string name="filename" value="models/roof.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="roofBSDF" />
	</shape>
	<bsdf type="roughplastic" id="vase_hangingBSDF">
		<float name="alpha" value="0.2" />
		<string name="distribution" value="ggx" />
		<float name="int_ior" value="50.0" />
		<float name="ext_ior" value="1.0" />
		<boolean name="nonlinear" value="true" />
		<texture name="specular_reflectance" type="bitmap">
			<string name="filename" value="textures/vase_hanging.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<texture name="diffuse_reflectance" type="bitmap">
			<string name="filename" value="textures/vase_hanging.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
	</bsdf>
	<shape type="obj" id="vase_hanging">
		<string name="filename" value="models/vase_hanging.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="vase_hangingBSDF" />
	</shape>
	<bsdf type="mask" id="chainBSDF">
		<texture name="opacity" type="bitmap">
			<string name="filename" value="textures/chain_texture_mask.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<bsdf type="twosided">
			<bsdf type="roughplastic">
				<float name="alpha" value="0.2" />
				<string name="distribution" value="ggx" />
				<float name="int_ior" value="50.0" />
				<float name="ext_ior" value="1.0" />
				<boolean name="nonlinear" value="true" />
				<rgb name="specular_reflectance" value="0.1 0.1 0.1" />
				<texture name="diffuse_reflectance" type="bitmap">
					<string name="filename" value="textures/chain_texture.png" />
					<string name="filter_type" value="bilinear" />
				</texture>
			</bsdf>
		</bsdf>
	</bsdf>
	<shape type="obj" id="chain">
		<string name="filename" value="models/chain.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="chainBSDF" />
	</shape>
	<bsdf type="roughplastic" id="bricksBSDF">
		<float name="alpha" value="1.0" />
		<string name="distribution" value="ggx" />
		<float name="int_ior" value="10.0" />
		<float name="ext_ior" value="1.0" />
		<boolean name="nonlinear" value="true" />
		<texture name="specular_reflectance" type="bitmap">
			<string name="filename" value="textures/spnza_bricks_a_spec.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<texture name="diffuse_reflectance" type="bitmap">
			<string name="filename" value="textures/spnza_bricks_a_diff.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
	</bsdf>
	<shape type="obj" id="bricks">
		<string name="filename" value="models/bricks.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="bricksBSDF" />
	</shape>
	<bsdf type="mask" id="leafBSDF">
		<texture name="opacity" type="bitmap">
			<string name="filename" value="textures/sponza_thorn_mask.png" />
			<string name="filter_type" value="bilinear" />
		</texture>
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<texture name="reflectance" type="bitmap">
					<string name="filename" value="textures/sponza_thorn_diff.png" />
					<string name="filter_type" value="bilinear" />
				</texture>
			</bsdf>
		</bsdf>
	</bsdf>
	<shape type="obj" id="leaf">
		<string name="filename" value="models/leaf.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="leafBSDF" />
	</shape>
	<bsdf type="roughconductor" id="BuddhaBSDF">
		<float name="alpha" value="0.02" />
		<string name="distribution" value="ggx" />
		<rgb name="specular_reflectance" value="1.0, 1.0, 1.0" />
		<rgb name="eta" value="0.17, 0.35, 1.5" />
		<rgb name="k" value="3.1, 2.7, 1.9" />
	</bsdf>
	<shape type="ply" id="Buddha">
		<string name="filename" value="models/happy_vrip.ply"/>
		<transform name="to_world">
			<matrix value="20 0 0 8 0 20 0 0 0 0 20 0 0 0 0 1" />
		</transform>
		<ref id="BuddhaBSDF" />
	</shape>
	<emitter type="envmap">
		<transform name="to_world">
			<matrix value="-4.37114e-008 0 1 0 0 1 0 0 -1 0 -4.37114e-008 0 0 0 0 1" />
		</transform>
		<string name="filename" value="textures/Sky 19.exr" />
		<float name="scale" value="10"/>
	</emitter>
</scene>
