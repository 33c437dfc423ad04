<?xml version="1.0" ?>
<scene>
	<integrator type="normals"/>
	<sampler type="independent">
		<integer name="sampleCount" value="32"/>
	</sampler>
	<camera type="perspective">
		<float name="fov" value="39.597755335771296"/>
		<float name="nearClip" value="0.10000000149011612"/>
		<float name="farClip" value="1000.0"/>
		<integer name="width" value="1920"/>
		<integer name="height" value="1080"/>
		<transform name="toWorld">
			<matrix value="-0.9659258127212524,-1.954029471562535e-08,-0.258819043636322,0.0,0.0,1.0,-7.549790126404332e-08,2.0000007152557373,0.258819043636322,-7.292537418379652e-08,-0.9659258127212524,9.999998092651367,0.0,0.0,0.0,1.0"/>
		</transform>
	</camera>
	<mesh type="obj">
		<string name="filename" value="meshes/Plane.obj"/>
		<bsdf type="diffuse">
			<color name="albedo" value="0.75,0.75,0.75"/>
		</bsdf>
	</mesh>
</scene>
