<!-- Foi baseado na cena matpreview.
 Disponível em: https://benedikt-bitterli.me/resources/ -->

<scene version="3.0.0">
  <default name="spp" value="512"/>
  <default name="width" value="700"/>
  <default name="height" value="700"/>
  <default name="max_depth" value="10"/>

  <integrator type="volpath">
    <integer name="max_depth" value="$max_depth"/>
  </integrator>

  <sensor type="perspective" id="camera">
    <!-- Especifica para qual eixo da imagem o parâmetro fov é aplicado -->
    <string name="fov_axis" value="smaller"/>
    <float name="focus_distance" value="6.0" />
    <float name="fov" value="28.8415" />

    <transform name="to_world">
      <lookat target="3.04072, -2.85176, 2.80939"
              origin="3.69558, -3.46243, 3.25463"
              up="-0.317366, 0.312466, 0.895346" />
    </transform>

    <sampler type="multijitter">
      <integer name="sample_count" value="$spp"/>
    </sampler>

    <film type="hdrfilm" id="film">
      <integer name="width" value="$width" />
      <integer name="height" value="$height" />
      <string name="pixel_format" value="rgb" />
      <rfilter type="gaussian" />
    </film>
  </sensor>

  <!-- Luz que irradia de todas as direções -->
  <emitter type="constant">
    <rgb name="radiance" value="1, 1, 1"/>
  </emitter>

  <bsdf type="diffuse" id="bsdf-diffuse">
    <rgb name="reflectance" value="0.18 0.18 0.18" />
  </bsdf>

  <texture type="checkerboard" id="texture-checkerboard">
    <rgb name="color0" value="0.4" />
    <rgb name="color1" value="0.2" />
    <transform name="to_uv">
        <scale x="8.000000" y="8.000000" />
    </transform>
  </texture>

  <bsdf type="diffuse" id="bsdf-plane">
    <ref name="reflectance" id="texture-checkerboard" />
  </bsdf>

  <!-- <bsdf type="roughconductor" id="bsdf-matpreview">
    <string name="material" value="Au"/>
    <string name="distribution" value="ggx"/>
    <float name="alpha" value="0.5"/>
  </bsdf> -->

  <bsdf type="roughconductor_heitz" id="bsdf-matpreview">
    <string name="material" value="Au"/>
    <string name="distribution" value="ggx"/>
    <float name="alpha" value="0.5"/>
    <integer name="maxBounces" value="10" />
  </bsdf>

  <shape type="serialized" id="shape-plane">
    <string name="filename" value="matpreview.serialized" />
    <integer name="shape_index" value="0" />
    <transform name="to_world">
        <rotate z="1" angle="-4.3" />
        <matrix value="3.38818 -4.06354 0 -1.74958 4.06354 3.38818 0 1.43683 0 0 5.29076 -0.0120714 0 0 0 1" />
    </transform>
    <ref name="bsdf" id="bsdf-plane" />
  </shape>

  <shape type="serialized" id="shape-matpreview-interior">
    <string name="filename" value="matpreview.serialized" />
    <integer name="shape_index" value="1" />
    <transform name="to_world">
        <matrix value="1 0 0 0 0 1 0 0 0 0 1 0.0252155 0 0 0 1" />
    </transform>
    <ref name="bsdf" id="bsdf-diffuse" />
  </shape>

  <shape type="serialized" id="shape-matpreview-exterior">
    <string name="filename" value="matpreview.serialized" />
    <integer name="shape_index" value="2" />
    <transform name="to_world">
        <matrix value="0.614046 0.614047 0 -1.78814e-07 -0.614047 0.614046 0 2.08616e-07 0 0 0.868393 1.02569 0 0 0 1" />
        <translate z="0.01" />
    </transform>

    <ref name="bsdf" id="bsdf-matpreview" />
  </shape>

</scene>
