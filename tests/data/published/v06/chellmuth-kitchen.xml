<?xml version="1.0" encoding="utf-8"?>

<scene version="0.6.0">
	<integrator type="path">
		<integer name="maxDepth" value="3"/>
        <integer name="rrDepth" value="9999" />
		<!-- <boolean name="strictNormals" value="true"/> -->
	</integrator>

	<sensor type="thinlens">
        <float name="shutterOpen" value="0" />
        <float name="shutterClose" value="1" />

        <float name="apertureRadius" value="0.015" />
        <float name="focusDistance" value="7.3" />

		<float name="fov" value="60"/>
        <animation name="toWorld">
          <transform time="0">
			<matrix value="-0.89874 -0.0182716 -0.4381 1.211 0 0.999131 -0.0416703 1.80475 0.438481 -0.0374507 -0.89796 3.85239 0 0 0 1"/>
          </transform>
          <transform time="1">
			<matrix value="-0.89874 -0.0182716 -0.4381 1.211 0 0.999131 -0.0416703 1.80475 0.438481 -0.0374507 -0.89796 3.85239 0 0 0 1"/>
          </transform>
        </animation>

		<sampler type="independent">
			<integer name="sampleCount" value="200"/>
		</sampler>

		<film type="ldrfilm">
			<integer name="width" value="640"/>
			<integer name="height" value="360"/>
			<string name="fileFormat" value="png"/>
			<string name="pixelFormat" value="luminance"/>
			<float name="gamma" value="2.2"/>
			<boolean name="banner" value="false"/>
		</film>
	</sensor>

	<bsdf type="twosided" id="ChromeHandle">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.64, 0.64, 0.64"/>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="SteelPot">
		<bsdf type="roughconductor">
			<float name="alpha" value="0.1"/>
			<string name="distribution" value="ggx"/>
			<float name="extEta" value="1"/>
			<rgb name="specularReflectance" value="0.578596, 0.578596, 0.578596"/>
			<rgb name="eta" value="1.65746, 0.880369, 0.521229"/>
			<rgb name="k" value="9.22387, 6.26952, 4.837"/>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="KettleGreen">
		<bsdf type="roughplastic">
			<float name="alpha" value="0.1"/>
			<string name="distribution" value="ggx"/>
			<float name="intIOR" value="1.5"/>
			<float name="extIOR" value="1"/>
			<boolean name="nonlinear" value="true"/>
			<rgb name="diffuseReflectance" value="0.0399472, 0.14198, 0.0033027"/>
		</bsdf>
	</bsdf>

	<bsdf type="thindielectric" id="RadioGlass">
		<float name="intIOR" value="1.5"/>
		<float name="extIOR" value="1"/>
	</bsdf>

	<bsdf type="twosided" id="SmallWorktop">
		<bsdf type="roughplastic">
			<float name="alpha" value="0.04"/>
			<string name="distribution" value="ggx"/>
			<float name="intIOR" value="1.5"/>
			<float name="extIOR" value="1"/>
			<boolean name="nonlinear" value="true"/>

			<texture name="diffuseReflectance" type="bitmap">
				<string name="filename" value="textures/Worktopt-light.jpg"/>
				<string name="filterType" value="trilinear"/>
			</texture>
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="Plates">
		<bsdf type="plastic">
			<float name="intIOR" value="1.5"/>
			<float name="extIOR" value="1"/>
			<boolean name="nonlinear" value="true"/>
			<rgb name="diffuseReflectance" value="0.578596, 0.578596, 0.578596"/>
		</bsdf>
	</bsdf>

	<bsdf type="dielectric" id="WineGlasses">
		<float name="intIOR" value="1.5"/>
		<float name="extIOR" value="1"/>
	</bsdf>

	<bsdf type="twosided" id="Carrots">
		<bsdf type="diffuse">
			<texture name="reflectance" type="bitmap">
				<string name="filename" value="textures/Kitchen-carrot-uv.png"/>
				<string name="filterType" value="trilinear"/>
			</texture>
		</bsdf>
	</bsdf>

	<bsdf type="dielectric" id="CookerGlass">
		<float name="intIOR" value="1.5"/>
		<float name="extIOR" value="1"/>
		<rgb name="specularTransmittance" value="0, 0, 0"/>
	</bsdf>

	<bsdf type="twosided" id="RadioDialLine">
		<bsdf type="conductor">
			<string name="material" value="none"/>
		</bsdf>
	</bsdf>

	<bsdf type="mask" id="Blinds">
		<rgb name="opacity" value="0.612066, 0.612066, 0.612066"/>

		<bsdf type="twosided">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0.612066, 0.499505, 0.378676"/>
			</bsdf>
		</bsdf>
	</bsdf>

	<shape type="obj">
		<string name="filename" value="models/Mesh217.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>

		<ref id="Blinds"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh100.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>

		<ref id="SmallWorktop"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh101.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>

		<ref id="CookerGlass"/>
	</shape>

	<shape type="obj">
		<string name="filename" value="models/Mesh102.obj"/>
		<transform name="toWorld">
			<matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/>
		</transform>

		<ref id="RadioDialLine"/>
	</shape>

	<shape type="rectangle">
		<transform name="toWorld">
			<matrix value="0.811764 1.25471e-014 5.48452e-022 0.060314 -9.254e-015 1.10064 6.63724e-009 1.97379 0 5.90839e-008 0.549328 -3.1173 0 0 0 1"/>
		</transform>

		<bsdf type="twosided">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0, 0, 0"/>
			</bsdf>
		</bsdf>

		<emitter type="area">
			<rgb name="radiance" value="16.032, 16.032, 16.032"/>
		</emitter>
	</shape>

	<shape type="rectangle">
		<transform name="toWorld">
			<matrix value="-0.0290284 3.30012e-015 -7.54979e-008 -2.38843 4.38317e-009 2.18557e-008 -0.5 1.6129 0 -0.244301 -1.06788e-008 -1.04852 0 0 0 1"/>
		</transform>

		<bsdf type="twosided">
			<bsdf type="diffuse">
				<rgb name="reflectance" value="0, 0, 0"/>
			</bsdf>
		</bsdf>

		<emitter type="area">
			<rgb name="radiance" value="11.2212, 11.2212, 11.2212"/>
		</emitter>
	</shape>

	<bsdf type="twosided" id="MotionSphere">
		<bsdf type="diffuse">
			<rgb name="reflectance" value="0.63, 0.065, 0.05"/>
		</bsdf>
	</bsdf>

    <shape type="sphere">
      <float name="radius" value="0.4" />
      <animation name="toWorld">
        <transform time="0">
          <matrix value="1 0 0 -1 0 1 0 2.1 0 0 1 -1.8 0 0 0 1" />
        </transform>
        <transform time="1">
          <matrix value="1 0 0 -0.9 0 1 0 1.95 0 0 1 -1.8 0 0 0 1" />
        </transform>
      </animation>
      <ref id="MotionSphere" />
    </shape>

</scene>
