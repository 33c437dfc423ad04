<?xml version="1.0" encoding="utf-8"?>

<scene version="0.5.0" >
	<integrator type="path" >
		<integer name="maxDepth" value="65" />
	</integrator>
	<sensor type="perspective" >
		<float name="fov" value="60" />
		<transform name="toWorld" >
			<matrix value="-0.993341 -0.0130485 -0.114467 4.44315 0 0.993565 -0.11326 16.9344 0.115208 -0.112506 -0.98695 49.9102 0 0 0 1"/>
		</transform>
		<sampler type="independent" >
			<integer name="sampleCount" value="256" />
		</sampler>
		<film type="hdrfilm" >
			<integer name="width" value="1280" />
			<integer name="height" value="720" />
			<string name="fileFormat" value="openexr" />
			<string name="pixelFormat" value="rgb" />
			<boolean name="banner" value="false" />
			<rfilter name="rfilter" type="tent" />
			<boolean name="high_quality_edges" value="true" />
		</film>
	</sensor>
	<bsdf type="twosided" id="Wall" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="0.578596, 0.578596, 0.578596"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Mirror" >
		<bsdf type="conductor" >
			<string name="material" value="none" />
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="StainlessRough" >
		<bsdf type="roughconductor" >
			<float name="alpha" value="0.01" />
			<string name="distribution" value="ggx" />
			<rgb name="specularReflectance" value="0.578596, 0.578596, 0.578596"/>
			<rgb name="eta" value="1.65746, 0.880369, 0.521229"/>
			<rgb name="k" value="9.22387, 6.26952, 4.837"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Wood" >
		<bsdf type="roughplastic" >
			<float name="alpha" value="0.1" />
			<string name="distribution" value="ggx" />
			<float name="intIOR" value="1.5" />
			<float name="extIOR" value="1" />
			<boolean name="nonlinear" value="true" />
			<texture name="diffuseReflectance" type="bitmap" >
				<string name="filename" value="textures/WoodPanel.png" />
				<string name="filterType" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Label" >
		<bsdf type="diffuse" >
			<texture name="reflectance" type="bitmap" >
				<string name="filename" value="textures/Label.png" />
				<string name="filterType" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="roughdielectric" id="RoughGlass" >
		<float name="alpha" value="0.1" />
		<string name="distribution" value="ggx" />
		<float name="intIOR" value="1.5" />
		<float name="extIOR" value="1" />
	</bsdf>
	<bsdf type="twosided" id="Plastic" >
		<bsdf type="plastic" >
			<float name="intIOR" value="1.5" />
			<float name="extIOR" value="1" />
			<boolean name="nonlinear" value="true" />
			<rgb name="diffuseReflectance" value="0.578596, 0.578596, 0.578596"/>
		</bsdf>
	</bsdf>
	<shape type="obj" >
		<string name="filename" value="models/Mesh029.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="RoughGlass" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh038.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Plastic" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh036.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Label" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh028.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="StainlessRough" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh018.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="Wall" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh017.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Mirror" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh006.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="Wood" />
	</shape>
</scene>
