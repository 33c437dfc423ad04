<?xml version="1.0"?>
<scene version="3.0.0">
    <default name="refl" value="0.25"/>
    <include filename="inc_materials.xml"/>
    <shape type="cube">
        <ref id="incmat"/>
    </shape>
</scene>
