<?xml version='1.0' encoding='utf-8'?>
<scene version="0.5.0">
	<integrator type="path">
		<integer name="maxDepth" value="-1"/>
		<integer name="rrDepth" value="5"/>
		<boolean name="strictNormals" value="false"/>
		<boolean name="hideEmitters" value="false"/>
	</integrator>

	<sensor type="perspective">
		<float name="fov" value="54.4322231146"/>
		<string name="fovAxis" value="x"/>
		<float name="nearClip" value="0.1"/>
		<float name="farClip" value="10000.0"/>
		<transform name="toWorld">
			<lookat origin="-10 0 250" target="-10 0 0" up="0 1 0"/>
		</transform>
		<sampler type="independent">
			<integer name="sampleCount" value="8"/>
		</sampler>
		<film type="hdrfilm">
			<string name="fileFormat" value="openexr"/>
			<string name="pixelFormat" value="rgba"/>
			<string name="componentFormat" value="float32"/>
			<boolean name="attachLog" value="true"/>
			<boolean name="banner" value="false"/>
			<boolean name="highQualityEdges" value="false"/>
			<integer name="height" value="540"/>
			<integer name="width" value="960"/>
		</film>
	</sensor>

	<bsdf type="twosided" id="RWingRoughConductorShader1">
		<bsdf type="roughconductor">
			<string name="distribution" value="beckmann"/>
			<float name="alpha" value="0.10000000149"/>
			<string name="material" value="Cu"/>
			<float name="extEta" value="1.0"/>
			<srgb name="specularReflectance" value="1.0 1.0 1.0"/>
		</bsdf>
	</bsdf>

	<bsdf type="dielectric" id="RWingDielectricShader1">
		<float name="intIOR" value="1.29999995232"/>
		<float name="extIOR" value="1.0"/>
		<srgb name="specularReflectance" value="1.0 0.99 0.98"/>
		<srgb name="specularTransmittance" value="1.0 0.99 0.98"/>
	</bsdf>

	<shape type="obj">
		<string name="filename" value="lightBase.obj"/>
		<ref id="RWingRoughConductorShader1"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="lightTube.obj"/>
		<ref id="RWingDielectricShader1"/>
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

	<shape type="obj">
    	<string name="filename" value="emitter.obj"/>
    	<emitter type="area" id="RWingObjectAreaLightShader1">
    	    <rgb name="radiance" value="70.0 69.8 70.0"/>
    	    <float name="samplingWeight" value="51"/>
    	</emitter>
	</shape>

</scene>
