<?xml version='1.0' encoding='utf-8'?>

<scene version="0.5.0">
	<integrator type="path">
		<integer name="maxDepth" value="-1"/>
		<integer name="rrDepth" value="5"/>
	</integrator>

	<sensor type="perspective">
		<float name="farClip" value="10000"/>
		<float name="focusDistance" value="853.846"/>
		<float name="fov" value="55"/>
		<string name="fovAxis" value="y"/>
		<float name="nearClip" value="0.1"/>
		<transform name="toWorld">
			<lookat target="10 80 100" origin="10 80 135" up="0 1 0"/>
		</transform>
		<sampler type="ldsampler">
			<integer name="sampleCount" value="16"/>
		</sampler>
		<film type="hdrfilm">
			<boolean name="banner" value="false"/>
			<string name="componentFormat" value="float32"/>
			<string name="fileFormat" value="openexr"/>
			<integer name="height" value="720"/>
			<boolean name="highQualityEdges" value="false"/>
			<integer name="width" value="1080"/>
			<rfilter type="gaussian"/>
		</film>
	</sensor>

<!-- working BSDF objs -->
	<shape type="ply" id="bag1_ply">
		<string name="filename" value="scene/bag1_ply.ply"/>
		<bsdf type="twosided">
			<bsdf type="roughplastic">
				<float name = "alpha" value = "0.1"/>
				<rgb name = "diffuseReflectance" value = "0.08235 0.1137 0.1608"/>
				<rgb name = "specularReflectance" value = "0.08235 0.1137 0.1608"/>
			</bsdf>
		</bsdf>
	</shape>

	<shape type="ply" id="leaves_ply">
		<string name="filename" value="scene/leaves_ply.ply"/>
		<bsdf type="roughdielectric">
			<string name = "distribution" value="ggx"/>
			<float name = "alpha" value = "0.08"/>
			<float name = "intIOR" value = "1.1"/>
			<rgb name = "specularReflectance" value = "0.76470588 0.85098039 0.30588235"/>
			<rgb name = "specularTransmittance" value = "0.76470588 0.85098039 0.30588235"/>
		</bsdf>
	</shape>
<!-- END working BSDF objs -->

	<!-- external emitters -->
	<shape type="ply" id="lights_ply">
		<string name="filename" value="scene/lights_ply.ply"/>
		<emitter type="area">
			<rgb name="radiance" value="100.0 100.0 100.0"/>
		</emitter>
	</shape>

	<shape type = "cube" id="areaLight">
		<transform name="toWorld">
			<scale x = "100" y = "100" z = "0.5"/>
			<translate x = "0" y ="125" z ="200"/>
		</transform>
		<emitter type="area">
			<rgb  name="radiance" value="3 3 3"/>
		</emitter>
	</shape>

	<shape type="ply" id="facade_ply">
		<string name="filename" value="scene/facade_ply.ply"/>
		<bsdf type="roughplastic">
			<texture name="diffuseReflectance" type="bitmap">
				<string name="filename" value="textures/AM206_004_facade_Diffuse.png"/>
			</texture>
		</bsdf>
	</shape>
</scene>
