<?xml version="1.0" encoding="utf-8"?>

<!-- MI test scene from Eric Veach's thesis - modeled
     after a file by Steve Marschner (CS667)
-->
<scene version="0.4.0">
	<integrator type="path">
		<integer name="maxDepth" value="10"/>
	</integrator>

	<sensor type="perspective">
		<string name="fovAxis" value="smaller"/>
		<float name="fov" value="28"/>
		<transform name="toWorld">
			<scale x="-1"/>
			<scale x="-1"/>
			<lookAt origin="0, 2, 15" target="0, -2, 2.5" up="0, 1, 0"/>
		</transform>

		<sampler type="independent">
			<integer name="sampleCount" value="256"/>
		</sampler>

		<film type="hdrfilm">
			<integer name="width" value="1536"/>
			<integer name="height" value="1024"/>
			<boolean name="banner" value="true"/>
			<rfilter name="rfilter" type="gaussian"/>
		</film>
	</sensor>

	<!--Sphere 0 -->
	<shape type="sphere">
		<point name="center" x="10" y="10" z="4"/>
		<float name="radius" value=".5"/>

		<emitter type="area">
			<rgb name="radiance" value="800, 800, 800"/>
		</emitter>

		<bsdf type="diffuse">
			<rgb name="reflectance" value="0,0,0"/>
		</bsdf>
	</shape>

	<!--Sphere 1 -->
	<shape type="sphere">
		<point name="center" x="-3.75" y="0" z="0"/>
		<float name="radius" value=".03333"/>

		<emitter type="area">
			<rgb name="radiance" value="901.803 901.803 901.803"/>
		</emitter>

		<bsdf type="diffuse">
			<rgb name="reflectance" value="0,0,0"/>
		</bsdf>
	</shape>

	<!--Sphere 4 -->
	<shape type="sphere">
		<point name="center" x="3.75" y="0" z="0"/>
		<float name="radius" value=".9"/>

		<emitter type="area">
			<rgb name="radiance" value="1.23457 1.23457 1.23457"/>
		</emitter>

		<bsdf type="diffuse">
			<rgb name="reflectance" value="0,0,0"/>
		</bsdf>
	</shape>

	<!-- Plate 1 -->
	<shape type="obj">
		<string name="filename" value="plate1.obj"/>

		<bsdf type="roughplastic">
			<rgb name="diffuseReflectance" value="0.07 0.09 0.13"/>
			<spectrum name="specularReflectance" value="1"/>
			<float name="intIOR" value="2"/>
			<float name="alpha" value="0.005"/>
		</bsdf>
	</shape>

	<!-- Plate 4 -->
	<shape type="obj">
		<string name="filename" value="plate4.obj"/>

		<bsdf type="roughplastic">
			<rgb name="diffuseReflectance" value="0.07 0.09 0.13"/>
			<spectrum name="specularReflectance" value="1"/>
			<float name="intIOR" value="2"/>
			<float name="alpha" value="0.1"/>
		</bsdf>
	</shape>

	<!-- Floor -->
	<shape type="obj">
		<string name="filename" value="floor.obj"/>

		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.4 0.4 0.4"/>
		</bsdf>
	</shape>
</scene>
