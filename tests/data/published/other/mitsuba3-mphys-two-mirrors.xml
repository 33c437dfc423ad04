<scene version="3.0.1">
	<default name="integrator" value="path" />
	<default name="spp" value="1" />
	<default name="resy" value="1024" />
	<default name="resx" value="1024" />
	<default name="max_depth" value="60" />
	<integrator type="ptracer_c">
		<integer name="max_depth" value="$max_depth"/>
		<integer name="rr_depth" value="$max_depth"/>
		<boolean name="hide_emitters" value="false"/>
		<!-- <integer name="samples_per_pass" value="64"/> -->
	</integrator>
	<!-- <integrator type="path"/> -->
	<sensor type="perspective">
		<float name="fov" value="90" />

		<transform name="to_world">
            <lookat origin="2, 0, 0" target="3, 0, 0" up="0, 0, 1"/>
		</transform>
		<sampler type="independent">
			<integer name="sample_count" value="$spp" />
		</sampler>
		<film type="hdrfilm">
			<integer name="width" value="$resx" />
			<integer name="height" value="$resy" />
			<string name="file_format" value="openexr" />
			<string name="pixel_format" value="rgb" />
			<!-- <string name="pixel_format" value="xyz" /> -->
			<string name="component_format" value="uint32" />
			<rfilter type="tent" />
		</film>
	</sensor>
    <emitter type="photon" id="pE1">
		<string name="filename" value="bintxt/emitters.txt"/>
        <rgb name="intensity" value="20000.0"/>
    </emitter>

	<bsdf type="twosided" id="MirrorBSDF">
		<bsdf type="conductor">
			<string name="material" value="none" />
		</bsdf>
	</bsdf>

	<bsdf type="twosided" id="RoughMirrorBSDF">
		<bsdf type="roughconductor">
			<string name="material" value="none" />
			<spectrum name="alpha" value="0.01"/>
		</bsdf>
	</bsdf>

	<!-- A white detector which can tell the output easily-->
	<shape type="rectangle" id="detector">
		<transform name="to_world">
			<lookat origin="3,0,0" target="0,0,0" up="0, 0, 1"/>
		</transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="1, 1, 1" />
        </bsdf>		
    </shape>
</scene>
