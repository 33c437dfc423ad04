<?xml version="1.0" encoding="utf-8"?>

<scene version="0.6.0">
	<integrator type="path">
      <integer name="maxDepth" value="3" />
      <integer name="rrDepth" value="9999" />
	</integrator>

	<sensor type="thinlens">
        <float name="shutterOpen" value="0" />
        <float name="shutterClose" value="1" />

        <float name="apertureRadius" value="0.08" />
        <float name="focusDistance" value="7.3" />

		<float name="fov" value="35"/>
		<transform name="toWorld">
			<matrix value="-0.999971 0.000344842 -0.00764602 0.0324209 -2.91047e-011 0.998984 0.045055 1.52673 0.00765379 0.0450537 -0.998955 4.88197 0 0 0 1"/>
		</transform>

		<sampler type="independent">
			<integer name="sampleCount" value="100"/>
		</sampler>

		<film type="ldrfilm">
			<integer name="width" value="360"/>
			<integer name="height" value="640"/>
			<string name="fileFormat" value="png"/>
			<string name="pixelFormat" value="luminance"/>
			<float name="gamma" value="2.2"/>
			<boolean name="banner" value="false"/>
		</film>
	</sensor>

	<bsdf type="twosided" id="WoodStairs">
		<bsdf type="roughplastic">
			<float name="alpha" value="0.1"/>
			<string name="distribution" value="ggx"/>
			<float name="intIOR" value="1.5"/>
			<float name="extIOR" value="1"/>
			<boolean name="nonlinear" value="true"/>

			<texture name="diffuseReflectance" type="bitmap">
				<string name="filename" value="textures/WoodPanel.jpg"/>
				<string name="filterType" value="trilinear"/>
			</texture>
		</bsdf>
	</bsdf>

	<bsdf type="bumpmap">
		<texture name="map" type="bitmap">
			<string name="filename" value="textures/BrushedAluminium.jpg"/>
			<string name="filterType" value="trilinear"/>

			<float name="gamma" value="1.0"/>
		</texture>

		<bsdf type="twosided" id="BrushedAluminium">
			<bsdf type="roughconductor">
				<float name="alpha" value="0.1"/>
				<string name="distribution" value="ggx"/>
				<float name="extEta" value="1"/>
				<rgb name="specularReflectance" value="0.578596, 0.578596, 0.578596"/>
				<rgb name="eta" value="1.65746, 0.880369, 0.521229"/>
				<rgb name="k" value="9.22387, 6.26952, 4.837"/>
			</bsdf>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="Gold">
		<bsdf type="conductor">
			<float name="extEta" value="1"/>
			<rgb name="specularReflectance" value="1, 1, 1"/>
			<rgb name="eta" value="0.143119, 0.374957, 1.44248"/>
			<rgb name="k" value="3.98316, 2.38572, 1.60322"/>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="Emission">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="1, 1, 1"/>
		</bsdf>
	</bsdf>

	<shape type="obj">
		<string name="filename" value="models/Mesh334.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true"/>

		<ref id="WoodStairs"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh489.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>

		<ref id="BrushedAluminium"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh003.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Gold"/>
	</shape>

	<shape type="rectangle">
		<transform name="toWorld">
			<matrix value="-1.03225 -6.81307e-015 1.55865e-007 -0.481175 -1.55865e-007 4.51209e-008 -1.03225 7.14059 0 -1.08037 -4.72247e-008 -1.65275 0 0 0 1"/>
		</transform>
		<ref id="Emission"/>
		<emitter type="area">
			<rgb name="radiance" value="30, 30, 30"/>
		</emitter>
	</shape>
</scene>
