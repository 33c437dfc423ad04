<?xml version="1.0" encoding="utf-8"?>

<scene version="0.5.0" >
	<integrator type="path" >
		<integer name="maxDepth" value="65" />
	</integrator>
	<sensor type="perspective" >
		<float name="fov" value="90" />
		<transform name="toWorld" >
			<matrix value="0.264209 0.071763 -0.961792 5.10518 -2.81996e-008 0.997228 0.074407 0.731065 0.964465 -0.019659 0.263476 -2.31789 0 0 0 1"/>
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
	<bsdf type="twosided" id="Floor" >
		<bsdf type="roughplastic" >
			<float name="alpha" value="0.15" />
			<string name="distribution" value="ggx" />
			<float name="intIOR" value="1.5" />
			<float name="extIOR" value="1" />
			<boolean name="nonlinear" value="true" />
			<texture name="diffuseReflectance" type="bitmap" >
				<string name="filename" value="textures/wood.jpg" />
				<string name="filterType" value="bilinear" />
			</texture>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="MattePaint" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="0.578596, 0.578596, 0.578596"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="FireplaceGlass" >
		<bsdf type="conductor" >
			<string name="material" value="none" />
		</bsdf>
	</bsdf>
	<bsdf type="mask" id="Leaves" >
		<texture name="opacity" type="bitmap" >
			<string name="filename" value="textures/leaf.png" />
			<string name="filterType" value="bilinear" />
		</texture>
		<bsdf type="twosided" >
			<bsdf type="diffuse" >
				<texture name="reflectance" type="bitmap" >
					<string name="filename" value="textures/leaf.png" />
					<string name="filterType" value="bilinear" />
				</texture>
			</bsdf>
		</bsdf>
	</bsdf>
	<bsdf type="dielectric" id="Glass" >
		<float name="intIOR" value="1.5" />
		<float name="extIOR" value="1" />
	</bsdf>
	<shape type="obj" >
		<string name="filename" value="models/Mesh035.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="MattePaint" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh025.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Leaves" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh056.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="FireplaceGlass" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh019.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Floor" />
	</shape>
</scene>
