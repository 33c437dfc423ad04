<?xml version="1.0" encoding="utf-8"?>

<scene version="0.5.0" >
	<integrator type="path" >
		<integer name="maxDepth" value="65" />
	</integrator>
	<sensor type="perspective" >
		<float name="fov" value="35" />
		<transform name="toWorld" >
			<matrix value="-0.999971 0.000344842 -0.00764602 0.0324209 -2.91047e-011 0.998984 0.045055 1.52673 0.00765379 0.0450537 -0.998955 4.88197 0 0 0 1"/>
		</transform>
		<sampler type="independent" >
			<integer name="sampleCount" value="256" />
		</sampler>
		<film type="hdrfilm" >
			<integer name="width" value="720" />
			<integer name="height" value="1280" />
			<string name="fileFormat" value="openexr" />
			<string name="pixelFormat" value="rgb" />
			<boolean name="banner" value="false" />
			<rfilter name="rfilter" type="tent" />
		</film>
	</sensor>
	<bsdf type="twosided" id="WoodFloor" >
		<bsdf type="roughplastic" >
			<float name="alpha" value="0.1" />
			<string name="distribution" value="ggx" />
			<float name="intIOR" value="1.5" />
			<float name="extIOR" value="1" />
			<boolean name="nonlinear" value="true" />
			<texture name="diffuseReflectance" type="bitmap" >
				<string name="filename" value="textures/WoodFloor.jpg" />
				<string name="filterType" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="WoodStairs" >
		<bsdf type="roughplastic" >
			<float name="alpha" value="0.1" />
			<string name="distribution" value="ggx" />
			<float name="intIOR" value="1.5" />
			<float name="extIOR" value="1" />
			<boolean name="nonlinear" value="true" />
			<texture name="diffuseReflectance" type="bitmap" >
				<string name="filename" value="textures/WoodPanel.jpg" />
				<string name="filterType" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Lampshade" >
		<bsdf type="diffuse" >
			<texture name="reflectance" type="bitmap" >
				<string name="filename" value="textures/Fabric.jpg" />
				<string name="filterType" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Brass" >
		<bsdf type="roughconductor" >
			<float name="alpha" value="0.1" />
			<string name="distribution" value="ggx" />
			<rgb name="specularReflectance" value="1, 1, 1"/>
			<rgb name="eta" value="2.8656, 2.11918, 1.94008"/>
			<rgb name="k" value="3.03233, 2.05611, 1.61629"/>
		</bsdf>
	</bsdf>
	<bsdf type="bumpmap" >
		<texture name="map" type="bitmap" >
			<string name="filename" value="textures/BrushedAluminium.jpg" />
			<string name="filterType" value="bilinear" />
		</texture>
		<bsdf type="twosided" id="BrushedAluminium" >
			<bsdf type="roughconductor" >
				<float name="alpha" value="0.1" />
				<string name="distribution" value="ggx" />
				<rgb name="specularReflectance" value="0.578596, 0.578596, 0.578596"/>
				<rgb name="eta" value="1.65746, 0.880369, 0.521229"/>
				<rgb name="k" value="9.22387, 6.26952, 4.837"/>
			</bsdf>
		</bsdf>
	</bsdf>
	<bsdf type="dielectric" id="Glass" >
		<float name="intIOR" value="1.5" />
		<float name="extIOR" value="1" />
	</bsdf>
	<bsdf type="twosided" id="WhitePaint" >
		<bsdf type="roughplastic" >
			<float name="alpha" value="0.2" />
			<string name="distribution" value="ggx" />
			<float name="intIOR" value="1.5" />
			<float name="extIOR" value="1" />
			<boolean name="nonlinear" value="true" />
			<rgb name="diffuseReflectance" value="0.578596, 0.578596, 0.578596"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="StainlessSteel" >
		<bsdf type="conductor" >
			<rgb name="specularReflectance" value="0.578596, 0.578596, 0.578596"/>
			<rgb name="eta" value="1.65746, 0.880369, 0.521229"/>
			<rgb name="k" value="9.22387, 6.26952, 4.837"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Emission" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="1, 1, 1"/>
		</bsdf>
	</bsdf>
	<shape type="obj" >
		<string name="filename" value="models/Mesh524.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="WhitePaint" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh334.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="WoodStairs" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh489.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="BrushedAluminium" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh003.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Emission" />
	</shape>
	<shape type="rectangle" >
		<transform name="toWorld" >
			<matrix value="-1.03225 -6.81307e-015 1.55865e-007 -0.481175 -1.55865e-007 4.51209e-008 -1.03225 7.14059 0 -1.08037 -4.72247e-008 -1.65275 0 0 0 1"/>
		</transform>
		<bsdf type="twosided" >
			<bsdf type="diffuse" >
				<rgb name="reflectance" value="0, 0, 0"/>
			</bsdf>
		</bsdf>
		<emitter type="area" >
			<rgb name="radiance" value="30, 30, 30"/>
		</emitter>
	</shape>
</scene>
