<?xml version="1.0" encoding="utf-8"?>

<scene version="0.5.0" >
	<!-- <integrator type="sppm" >
		<integer name="maxDepth" value="9" />
		<integer name="photonCount" value="5000000" />
		<float name="initialRadius" value="0.05" />
		<float name="alpha" value="0.3" />
		<integer name="maxPasses" value="4" />
		<boolean name="strictNormals" value="true" />
	</integrator> -->
	<sensor type="perspective" >
		<float name="fov" value="19.5" />
		<transform name="toWorld" >
			<matrix value="-1 0 1.50996e-007 -1.03263e-006 0 1 0 0.990944 -1.50996e-007 0 -1 6.83879 0 0 0 1"/>
		</transform>
		<sampler type="independent" >
			<integer name="sampleCount" value="16" />
		</sampler>
		<film type="hdrfilm">  <integer name="width" value="512"/>
				<integer name="height" value="512"/>
		</film>
	</sensor>
	<bsdf type="twosided" id="LeftWall" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="0.63, 0.065, 0.05"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Floor" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="0.725, 0.71, 0.68"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="ShortBox" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="0.725, 0.71, 0.68"/>
		</bsdf>
	</bsdf>
	<bsdf type="twosided" id="Light" >
		<bsdf type="diffuse" >
			<rgb name="reflectance" value="0, 0, 0"/>
		</bsdf>
	</bsdf>
	<bsdf type="dielectric" id="Water" >
		<float name="intIOR" value="1.8" />
		<float name="extIOR" value="1" />
	</bsdf>
	<shape type="rectangle" >
		<transform name="toWorld" >
			<matrix value="-4.37114e-008 1 4.37114e-008 0 0 -8.74228e-008 2 0 1 4.37114e-008 1.91069e-015 0 0 0 0 1"/>
		</transform>
		<ref id="Floor" />
	</shape>
	<shape type="rectangle" >
		<transform name="toWorld" >
			<matrix value="-4.37114e-008 8.74228e-008 -2 -1 1 3.82137e-015 -8.74228e-008 1 0 -1 -4.37114e-008 0 0 0 0 1"/>
		</transform>
		<ref id="LeftWall" />
	</shape>
	<shape type="cube" >
		<transform name="toWorld" >
			<matrix value="0.146195 -0.0660334 7.05432e-009 0.5132 6.3904e-009 -2.88641e-009 -0.161384 0.15215 0.0649865 0.148551 3.08354e-016 0.44471 0 0 0 1"/>
		</transform>
		<ref id="ShortBox" />
	</shape>
	<shape type="rectangle" >
		<transform name="toWorld" >
			<matrix value="-0.0025 1.91069e-015 -4.37114e-008 -0.005 2.18557e-010 2.18557e-008 -0.5 1.98 0 -0.002 -8.74228e-011 -0.03 0 0 0 1"/>
		</transform>
		<ref id="Light" />
		<emitter type="area" >
			<rgb name="radiance" value="541127, 381972, 127324"/>
		</emitter>
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh001.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1.5 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<ref id="Water" />
	</shape>
	<shape type="obj" >
		<string name="filename" value="models/Mesh000.obj" />
		<transform name="toWorld" >
			<matrix value="1 0 0 0 0 1.5 0 0 0 0 1 0 0 0 0 1"/>
		</transform>
		<boolean name="faceNormals" value="true" />
		<ref id="Water" />
	</shape>
</scene>
