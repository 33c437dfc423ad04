<?xml version="1.0" encoding="utf-8"?>

<scene version="0.5.0">
	<integrator type="photonmapper">
		<integer name = "directSamples" value = "128"/>
		<integer name = "glossySamples" value = "128"/>
		<integer name="maxDepth" value="-1"/>
		<integer name="rrDepth" value="5"/>
		<boolean name="hideEmitters" value="false"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="70"/>
		<string name="fovAxis" value="x"/>
		<float name="nearClip" value="0.1"/>
		<float name="farClip" value="10000.0"/>
		<transform name="toWorld">
			<lookat origin="-16 -12 120" target="-16 -12 0" up="0 1 0"/>
		</transform>

		<sampler type="ldsampler">
			<integer name="sampleCount" value="1"/>
		</sampler>

		<film type="hdrfilm">
			<string name="fileFormat" value="openexr"/>
			<string name="pixelFormat" value="rgba"/>
			<string name="componentFormat" value="float32"/>
			<boolean name="banner" value="false"/>
			<boolean name="highQualityEdges" value="false"/>
			<integer name="height" value="960"/>
			<integer name="width" value="1280"/>
		</film>
	</sensor>

    <shape id="metal_part_mesh" type="serialized">
		<string name="filename" value="lum/metal_part.serialized"/>
		<bsdf type="roughconductor">
			<float name = "alpha" value = "0.1"/>
            <string name = "material" value = "Au"/>
		</bsdf>
	</shape>

	<shape id="external_metal_part_mesh" type="serialized">
		<string name="filename" value="lum/external_metal_part.serialized"/>
		<bsdf type="roughconductor">
			<float name = "alpha" value = "0.1"/>
            <string name = "material" value = "Au"/>
		</bsdf>
	</shape>

	<shape id="glass_part_mesh" type="serialized">
		<string name="filename" value="lum/glass_part.serialized"/>
		<bsdf type="roughdielectric">
			<float name = "alpha" value = "0.3"/>
            <float name = "intIOR" value = "1.35"/>
		</bsdf>
    </shape>

	<shape type="obj" id="emitters">
		<string name="filename" value="lum/emitters.obj"/>
		<emitter type="area">
			<rgb name="radiance" value="382.5 370.5 345"/>
		</emitter>
	</shape>

	<shape type="obj">
		<string name="filename" value="cube.obj"/>
		<bsdf type="twosided" id="RWingConductorShader33">
			<bsdf type="mixturebsdf">
				<string name="weights" value="0.5, 0.5"/>
				<bsdf type="roughconductor">
					<string name="material" value="Al"/>
					<string name="distribution" value="as"/>
					<float name="alphaU" value="0.8"/>
					<float name="alphaV" value="0.8"/>
				</bsdf>
				<bsdf type="roughplastic">
					<string name="distribution" value="beckmann"/>
					<float name="intIOR" value="1.61"/>
					<float name="alpha" value="0.8"/>
					<spectrum name="specularReflectance" value="0.7,0.58,0.75"/>
					<spectrum name="diffuseReflectance" value="0.6,0.58,0.65"/>
				</bsdf>
			</bsdf>
		</bsdf>
	</shape>

</scene>
