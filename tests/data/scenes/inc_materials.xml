<scene version="3.0.0">
    <bsdf type="diffuse" id="incmat">
        <rgb name="reflectance" value="$refl"/>
    </bsdf>
</scene>
