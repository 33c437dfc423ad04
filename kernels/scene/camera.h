/* Perspective and thin-lens camera (Mitsuba conventions: camera looks down +z of its
 * frame, image left = +x, image top = +y). Film coordinates (fx, fy) in pixels, row 0 top. */
#ifndef MLT_CAMERA_H
#define MLT_CAMERA_H

MLT_INLINE Ray camera_ray(__global const Camera* c, float2 film, float2 u_lens, float u_time)
{
    float x = (1.0f - 2.0f * film.x / (float)c->width) * c->tan_half_x;
    float y = (1.0f - 2.0f * film.y / (float)c->height) * c->tan_half_y;
    float3 d = mlt_normalize((float3)(x, y, 1.0f));
    float3 o = (float3)(0.0f, 0.0f, 0.0f);
    if (c->aperture_radius > 0.0f) {
        float2 lens = sample_disk_concentric(u_lens) * c->aperture_radius;
        float3 focus = d * (c->focus_distance / d.z);
        o = (float3)(lens.x, lens.y, 0.0f);
        d = mlt_normalize(focus - o);
    }
    Ray r;
    r.o = garr3(c->pos) + garr3(c->axis_x) * o.x + garr3(c->axis_y) * o.y;
    r.d = mlt_normalize(garr3(c->axis_x) * d.x + garr3(c->axis_y) * d.y + garr3(c->axis_z) * d.z);
    r.tmin = c->near_clip / d.z;
    r.tmax = c->far_clip / d.z;
    r.time = u_time;   /* normalised shutter time in [0, 1] */
    return r;
}

#endif
