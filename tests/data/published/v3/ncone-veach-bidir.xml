<scene version="3.0.0">
	<default name="integrator" value="path" />
	<default name="spp" value="64" />
	<default name="resy" value="1024" />
	<default name="resx" value="1024" />
	<default name="max_depth" value="7" />
	<integrator type="$integrator">
		<integer name="max_depth" value="$max_depth" />
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="35" />
		<transform name="to_world">
			<matrix value="-0.00500708 -0.00467005 -0.999977 16.2155 0 0.999989 -0.00467011 4.05167 0.999987 -2.34659e-005 -0.00502464 0.0114864 0 0 0 1" />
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
	<bsdf type="twosided" id="DiffuseBSDF">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.5, 0.5, 0.5" />
		</bsdf>
	</bsdf>
	<bsdf type="diffuse" id="CheckerBSDF">
		<texture name="reflectance" type="checkerboard">
			<rgb name="color1" value="0.63, 0.065, 0.05" />
			<rgb name="color0" value="0.14, 0.45, 0.091" />
			<transform name="to_uv">
				<scale x="10.000000" y="10.000000" />
			</transform>
		</texture>
	</bsdf>
	<bsdf type="roughdielectric" id="GlassBSDF">
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
		<float name="alpha" value="0.05" />
		<string name="distribution" value="ggx" />
		<boolean name="sample_visible" value="false" />
	</bsdf>
	<bsdf type="roughdielectric" id="BunnyBSDF">
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
		<float name="alpha" value="0.1" />
		<string name="distribution" value="ggx" />
		<boolean name="sample_visible" value="false" />
	</bsdf>
	<bsdf type="twosided" id="LampBSDF">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.55, 0.57, 0.58" />
		</bsdf>
	</bsdf>
	<shape type="obj" id="Lamp_0001">
		<string name="filename" value="models/Mesh007.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<boolean name="face_normals" value="true" />
		<ref id="LampBSDF" />
	</shape>
	<shape type="rectangle" id="Diffuse_0002">
		<transform name="to_world">
			<matrix value="-1.20536e-008 0.275755 1.20536e-008 -2.48161 0 -6.64767e-009 0.152081 6 0.275754 1.20536e-008 5.2688e-016 2.5894 0 0 0 1" />
		</transform>
		<ref id="DiffuseBSDF" />
		<emitter type="area">
			<rgb name="radiance" value="523.258, 523.258, 523.258" />
		</emitter>
	</shape>
	<shape type="obj" id="Glass">
		<string name="filename" value="models/Mesh002.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="GlassBSDF" />
	</shape>
	<shape type="obj" id="Diffuse_0009">
		<string name="filename" value="models/Mesh010.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<boolean name="face_normals" value="true" />
		<ref id="CheckerBSDF" />
	</shape>
	<shape type="ply" id="Bunny_0001">
		<string name="filename" value="models/bun_zipper.ply" />
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="BunnyBSDF" />
	</shape>
</scene>
