<scene version="3.0.0">
	<default name="integrator" value="path" />
	<default name="spp" value="64" />
	<default name="resy" value="720" />
	<default name="resx" value="1280" />
	<default name="max_depth" value="33" />
	<integrator type="$integrator">
		<integer name="max_depth" value="$max_depth" />
	</integrator>
	<sensor type="perspective">
		<float name="fov" value="90" />
		<transform name="to_world">
			<matrix value="-0.900688 -0.0159147 -0.434176 2.25009 0 0.999329 -0.0366305 1.31171 0.434467 -0.0329926 -0.900083 6.17872 0 0 0 1" />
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
	<bsdf type="twosided" id="FloorBSDF">
		<bsdf type="roughplastic">
			<float name="alpha" value="0.15" />
			<string name="distribution" value="beckmann" />
			<float name="int_ior" value="1.5" />
			<float name="ext_ior" value="1" />
			<boolean name="nonlinear" value="true" />
			<texture name="diffuse_reflectance" type="bitmap">
				<string name="filename" value="textures/wood4.jpg" />
				<string name="filter_type" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="roughdielectric" id="TvScreenBSDF">
		<float name="alpha" value="0.05" />
		<string name="distribution" value="ggx" />
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
		<rgb name="specular_transmittance" value="0, 0, 0" />
	</bsdf>
	<bsdf type="dielectric" id="TvBevelBSDF">
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
		<rgb name="specular_transmittance" value="0, 0, 0" />
	</bsdf>
	<bsdf type="mask" id="CeilingLampshadeBSDF">
		<rgb name="opacity" value="0.893289, 0.893289, 0.893289" />
		<bsdf type="twosided">
			<bsdf type="diffuse">
				<texture name="reflectance" type="bitmap">
					<string name="filename" value="textures/Shade-paper.jpg" />
					<string name="filter_type" value="bilinear" />
				</texture>
			</bsdf>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="RadiatorKnobOuterBSDF">
		<bsdf type="roughconductor">
			<float name="alpha" value="0.1" />
			<string name="distribution" value="ggx" />
			<rgb name="specular_reflectance" value="0.49144, 0.491304, 0.4913" />
			<rgb name="eta" value="-0.0485226, 4.14275, 4.66977" />
			<rgb name="k" value="-0.0363742, 0.0937665, 1.30074" />
		</bsdf>
	</bsdf>
	<bsdf type="thindielectric" id="RadioGlassBSDF">
		<float name="int_ior" value="1.5" />
		<float name="ext_ior" value="1" />
	</bsdf>
	<bsdf type="twosided" id="LampStandBSDF">
		<bsdf type="plastic">
			<float name="int_ior" value="1.5" />
			<float name="ext_ior" value="1" />
			<boolean name="nonlinear" value="true" />
			<rgb name="diffuse_reflectance" value="0.578596, 0.578596, 0.578596" />
		</bsdf>
	</bsdf>
	<shape type="obj" id="LampStand">
		<string name="filename" value="models/Mesh138.obj" />
		<transform name="to_world">
			<matrix value="1 0 0 0.1 0 1 0 0 0 0 1 0 0 0 0 1" />
		</transform>
		<ref id="LampStandBSDF" />
	</shape>
	<shape type="obj" id="Floor">
		<string name="filename" value="models/Mesh001.obj" />
		<ref id="FloorBSDF" />
	</shape>
	<shape type="obj" id="TvScreen">
		<string name="filename" value="models/Mesh002.obj" />
		<ref id="TvScreenBSDF" />
	</shape>
	<shape type="obj" id="TvBevel">
		<string name="filename" value="models/Mesh003.obj" />
		<ref id="TvBevelBSDF" />
	</shape>
	<shape type="obj" id="Lampshade">
		<string name="filename" value="models/Mesh004.obj" />
		<ref id="CeilingLampshadeBSDF" />
	</shape>
	<shape type="obj" id="Knob">
		<string name="filename" value="models/Mesh005.obj" />
		<ref id="RadiatorKnobOuterBSDF" />
	</shape>
	<shape type="obj" id="RadioGlass">
		<string name="filename" value="models/Mesh006.obj" />
		<ref id="RadioGlassBSDF" />
	</shape>
	<shape type="rectangle">
		<transform name="to_world">
			<matrix value="1 0 0 0 0 1 0 3 0 0 1 0 0 0 0 1" />
		</transform>
		<emitter type="area">
			<rgb name="radiance" value="10, 10, 10" />
		</emitter>
	</shape>
</scene>
