<?xml version="1.0" encoding="utf-8"?>
<!-- OBJ with vt and no vn: normals recomputed on the uv-seam-split vertices -->
<scene version="3.0.0">
    <include filename="room.xml"/>
    <shape type="obj" id="lumpy">
        <string name="filename" value="lumpy_bare.obj"/>
        <transform name="to_world"><rotate y="1" angle="30"/><rotate x="1" angle="-15"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Au"/><string name="distribution" value="beckmann"/><float name="alpha" value="0.2"/></bsdf>
    </shape>
</scene>
