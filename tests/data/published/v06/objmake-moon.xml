  <scene  version="0.5.0">

    <integrator type="path"/>

    <sensor type="perspective">

      <transform name="toWorld">
        <lookAt origin="3, 3, 3" target="0, 0, 0" up="0, 1, 0"/>
      </transform>

      <float name="farClip" value="20"/>

      <sampler type="stratified">
        <integer name="sampleCount" value="128"/>
      </sampler>

      <film type="hdrfilm">
        <integer name="width" value="512"/>
        <integer name="height" value="512"/>
        <rfilter type="gaussian"/>
      </film>
    </sensor>

    <shape  type="obj">
      <string  name="filename"  value="moon.obj"/>
      <bsdf  type="roughplastic">
        <srgb  name="reflectance"  value="#eeddbb"/>
      </bsdf>
      <transform name="toWorld">
        <rotate y="1" angle="280" />
      </transform>
    </shape>

    <emitter  type="sunsky">
      <float name="scale"  value="2"/>
      <float name="hour" value="17" />
    </emitter>

  </scene>
