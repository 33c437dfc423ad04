<?xml version="1.0" encoding="utf-8"?>
<!-- the mesh as OBJ with vt and vn, smooth plastic -->
<scene version="3.0.0">
    <include filename="room.xml"/>
    <shape type="obj" id="lumpy">
        <string name="filename" value="lumpy.obj"/>
        <transform name="to_world"><rotate y="1" angle="30"/><rotate x="1" angle="-15"/></transform>
        <bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.15, 0.35, 0.6"/></bsdf>
    </shape>
</scene>
