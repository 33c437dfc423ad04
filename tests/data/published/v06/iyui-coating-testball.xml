<?xml version="1.0" encoding="utf-8"?>

<scene version="0.6.0">
	<integrator type="path">
		<integer name="maxDepth" value="65"/>
		<boolean name="strictNormals" value="true"/>
	</integrator>
<bsdf type="coating" id = "test_1">
    <float name="intIOR" value="1.7"/>
    <bsdf type="roughconductor">
        <string name="material" value="Cu"/>
        <float name="alpha" value="0.1"/>
    </bsdf>
</bsdf>
	<sensor type="perspective">
		<float name="fov" value="35"/>
		<transform name="toWorld">
			<matrix value="-0.721367 -0.373123 -0.583445 3.04068 -8.26273e-008 0.842456 -0.538765 3.17153 0.692553 -0.388647 -0.60772 3.20454 0 0 0 1"/>
		</transform>

		<sampler type="sobol">
			<integer name="sampleCount" value="64"/>
		</sampler>

		<film type="ldrfilm">
			<integer name="width" value="1280"/>
			<integer name="height" value="720"/>
			<string name="fileFormat" value="png"/>
			<string name="pixelFormat" value="rgb"/>
			<float name="gamma" value="2.2"/>
			<boolean name="banner" value="false"/>

			<rfilter type="tent"/>
		</film>
	</sensor>

	

	<bsdf type="twosided" id="RoughMetal">
		<bsdf type="roughconductor">
			<float name="alpha" value="0"/>
			<string name="distribution" value="beckmann"/>
			<float name="extEta" value="1"/>
			<rgb name="specularReflectance" value="1, 1, 1"/>
			<rgb name="eta" value="0.200438, 0.924033, 1.10221"/>
			<rgb name="k" value="3.91295, 2.45285, 2.14219"/>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="Material">
		<bsdf type="coating">
			<float name="intIOR" value="1.7"/>
			<float name="extIOR" value="1"/>
			<float name="thickness" value="5"/>
			<rgb name="sigmaA" value="0.1, 0.2, 0.5"/>

			<ref id="RoughMetal"/>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="Stand">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.2, 0.2, 0.2"/>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="Floor">
		<bsdf type="diffuse">
			<texture name="reflectance" type="checkerboard">
				<rgb name="color1" value="0.325, 0.31, 0.25"/>
				<rgb name="color0" value="0.725, 0.71, 0.68"/>
				<float name="uoffset" value="0"/>
				<float name="voffset" value="0"/>
				<float name="uscale" value="10"/>
				<float name="vscale" value="10"/>
			</texture>
		</bsdf>
	</bsdf>

	<shape type="rectangle">
		<transform name="toWorld">
			<matrix value="-1.88298 1.9602 2.50299e-007 -0.708772 -2.37623e-007 1.18811e-007 -2.71809 0 -1.9602 -1.88298 8.90586e-008 -0.732108 0 0 0 1"/>
		</transform>

		<ref id="Floor"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh001.obj"/>
		<transform name="toWorld">
			<matrix value="0.482906 0 0 0.0571719 0 0.482906 0 0.213656 0 0 0.482906 0.0682078 0 0 0 1"/>
		</transform>

		<ref id="Material"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh002.obj"/>
		<transform name="toWorld">
			<matrix value="0.482906 0 0 0.156382 0 0.482906 0 0.777229 0 0 0.482906 0.161698 0 0 0 1"/>
		</transform>
		<ref id="test_1"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh000.obj"/>
		<transform name="toWorld">
			<matrix value="0.482906 0 0 0.110507 0 0.482906 0 0.494301 0 0 0.482906 0.126194 0 0 0 1"/>
		</transform>

		<ref id="Stand"/>
	</shape>

	<emitter type="envmap">
		<transform name="toWorld">
			<matrix value="-0.922278 0 0.386527 0 0 1 0 0 -0.386527 0 -0.922278 1.17369 0 0 0 1"/>
		</transform>
		<string name="filename" value="textures/envmap.hdr"/>
	</emitter>
</scene>
