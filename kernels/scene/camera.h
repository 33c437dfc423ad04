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

/* ---------------------------------------------------------------- importance (BDPT)
 * The camera as a sensor with importance We normalised so that it integrates to 1 over
 * the film (pbrt's convention): image plane at z = 1 of area A = 4 tan_half_x tan_half_y,
 * lens of area pi r^2 (thin lens) or a pinhole (area 1, a delta in position):
 *   We(p_lens, d) = 1 / (A lens_area cos^4 theta)       (theta: angle of d to axis_z)
 *   pdf_pos = 1 / lens_area,  pdf_dir_w = 1 / (A cos^3 theta)
 * which is the density of camera_ray's directions when the film position is uniform over
 * the whole film. */
MLT_INLINE float camera_lens_area(__global const Camera* c)
{
    return c->aperture_radius > 0.0f ? MLT_PI * c->aperture_radius * c->aperture_radius : 1.0f;
}

MLT_INLINE float camera_plane_area(__global const Camera* c) { return 4.0f * c->tan_half_x * c->tan_half_y; }

/* Film position (pixels) of the ray leaving lens point p_lens along d (world, unit); 0 when
 * it misses the film or leaves backwards. Inverse of camera_ray. */
MLT_INLINE int camera_film_pos(__global const Camera* c, float3 p_lens, float3 d, float2* film)
{
    float3 ax = garr3(c->axis_x), ay = garr3(c->axis_y), az = garr3(c->axis_z);
    float3 dl = (float3)(mlt_dot(d, ax), mlt_dot(d, ay), mlt_dot(d, az));
    if (!(dl.z > 0.0f)) return 0;
    float x = dl.x / dl.z, y = dl.y / dl.z;
    if (c->aperture_radius > 0.0f) {
        /* the point on the plane of focus this ray reaches, seen from the lens centre */
        float3 o = p_lens - garr3(c->pos);
        float t = c->focus_distance / dl.z;
        x = (mlt_dot(o, ax) + dl.x * t) / c->focus_distance;
        y = (mlt_dot(o, ay) + dl.y * t) / c->focus_distance;
    }
    float fx = (1.0f - x / c->tan_half_x) * 0.5f * (float)c->width;
    float fy = (1.0f - y / c->tan_half_y) * 0.5f * (float)c->height;
    *film = (float2)(fx, fy);
    return fx >= 0.0f && fx < (float)c->width && fy >= 0.0f && fy < (float)c->height;
}

/* The pixel (row-major index) a film position falls in, clamped to the film. */
MLT_INLINE uint camera_film_pixel(__global const Camera* c, float2 film)
{
    uint x = (uint)clamp((int)floor(film.x), 0, (int)c->width - 1);
    uint y = (uint)clamp((int)floor(film.y), 0, (int)c->height - 1);
    return y * c->width + x;
}

MLT_INLINE float camera_we(__global const Camera* c, float3 p_lens, float3 d, float2* film)
{
    if (!camera_film_pos(c, p_lens, d, film)) return 0.0f;
    float cos_t = mlt_dot(d, garr3(c->axis_z));
    float c2 = cos_t * cos_t;
    return 1.0f / (camera_plane_area(c) * camera_lens_area(c) * c2 * c2);
}

/* Solid-angle density of camera_ray producing direction d (film position uniform over the film). */
MLT_INLINE float camera_pdf_dir_w(__global const Camera* c, float3 p_lens, float3 d)
{
    float2 film;
    if (!camera_film_pos(c, p_lens, d, &film)) return 0.0f;
    float cos_t = mlt_dot(d, garr3(c->axis_z));
    return 1.0f / (camera_plane_area(c) * cos_t * cos_t * cos_t);
}

/* Connect point p to the camera (light tracing, t = 1): a lens point from u_lens, the unit
 * direction wi from p toward it, its distance, We / pdf_w as the weight (pdf_w: the
 * solid-angle density at p of choosing that lens point) and the film position. 0 when p
 * is behind the camera, off the film, or outside the near/far clip range. */
typedef struct {
    float3 p_lens, wi;
    float dist, pdf_w, we;
    float2 film;
} CameraSample;

MLT_INLINE int camera_sample_wi(__global const Camera* c, float3 p, float2 u_lens, CameraSample* cs)
{
    float3 ax = garr3(c->axis_x), ay = garr3(c->axis_y), az = garr3(c->axis_z);
    cs->p_lens = garr3(c->pos);
    if (c->aperture_radius > 0.0f) {
        float2 l = sample_disk_concentric(u_lens) * c->aperture_radius;
        cs->p_lens += ax * l.x + ay * l.y;
    }
    float3 w = cs->p_lens - p;
    float d2 = mlt_dot(w, w);
    if (!(d2 > 0.0f)) return 0;
    cs->dist = mlt_sqrt(d2);
    cs->wi = w / cs->dist;
    float cos_l = -mlt_dot(cs->wi, az);
    float z = cs->dist * cos_l;      /* depth of p along the view axis, as camera_ray clips */
    if (!(cos_l > 0.0f) || z < c->near_clip || z > c->far_clip) return 0;
    cs->we = camera_we(c, cs->p_lens, -cs->wi, &cs->film);
    if (!(cs->we > 0.0f)) return 0;
    cs->pdf_w = d2 / (cos_l * camera_lens_area(c));
    return 1;
}

#endif
