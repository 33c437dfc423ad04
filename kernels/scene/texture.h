/* Reflectance textures: bitmap (RGB float texels, bilinear or nearest, repeat/clamp/mirror)
 * and checkerboard, as Mitsuba 3's `bitmap` and `checkerboard`. */
#ifndef MLT_TEXTURE_H
#define MLT_TEXTURE_H

/* codes MLT_TEX_*, MLT_FILTER_*, MLT_WRAP_*: common/constants.h */

MLT_INLINE int tex_wrap(int i, int n, uint mode)
{
    if (mode == MLT_WRAP_CLAMP) return clamp(i, 0, n - 1);
    if (mode == MLT_WRAP_MIRROR) {
        int p = i % (2 * n); if (p < 0) p += 2 * n;
        return p < n ? p : 2 * n - 1 - p;
    }
    int p = i % n; return p < 0 ? p + n : p;
}

MLT_INLINE float3 tex_texel(const SceneData* sc, __global const Texture* t, int x, int y)
{
    x = tex_wrap(x, (int)t->width, t->wrap);
    y = tex_wrap(y, (int)t->height, t->wrap);
    return vload3((uint)y * t->width + (uint)x, sc->texels + t->offset);
}

MLT_INLINE float3 tex_eval(const SceneData* sc, uint ti, float2 uv)
{
    __global const Texture* t = &sc->textures[ti];
    float u = t->to_uv[0] * uv.x + t->to_uv[1] * uv.y + t->to_uv[2];
    float v = t->to_uv[3] * uv.x + t->to_uv[4] * uv.y + t->to_uv[5];
    if (t->type == MLT_TEX_CHECKER) {
        int iu = (int)floor(2.0f * u), iv = (int)floor(2.0f * v);
        return ((iu + iv) & 1) ? garr3(t->color1) : garr3(t->color0);
    }
    /* Mitsuba 3: v = 0 is the top row of the bitmap (texels stored top row first); OBJ
     * uvs are flipped at load time (flip_tex_coords), as Mitsuba does */
    float x = u * (float)t->width, y = v * (float)t->height;
    if (t->filter == MLT_FILTER_NEAREST) return tex_texel(sc, t, (int)floor(x), (int)floor(y));
    x -= 0.5f; y -= 0.5f;
    float fx = floor(x), fy = floor(y);
    float ax = x - fx, ay = y - fy;
    int ix = (int)fx, iy = (int)fy;
    return (1.0f - ay) * ((1.0f - ax) * tex_texel(sc, t, ix, iy) + ax * tex_texel(sc, t, ix + 1, iy))
         + ay * ((1.0f - ax) * tex_texel(sc, t, ix, iy + 1) + ax * tex_texel(sc, t, ix + 1, iy + 1));
}

/* The gradient of texture ti's luminance with respect to the surface uv (Mitsuba's
 * eval_1_grad): a bitmap's bilinear interpolant differentiated in its cell (a nearest
 * lookup or a checkerboard is piecewise constant: 0), through to_uv. */
MLT_INLINE float2 tex_grad(const SceneData* sc, uint ti, float2 uv)
{
    __global const Texture* t = &sc->textures[ti];
    if (t->type == MLT_TEX_CHECKER || t->filter == MLT_FILTER_NEAREST) return (float2)(0.0f);
    float u = t->to_uv[0] * uv.x + t->to_uv[1] * uv.y + t->to_uv[2];
    float v = t->to_uv[3] * uv.x + t->to_uv[4] * uv.y + t->to_uv[5];
    float x = u * (float)t->width - 0.5f, y = v * (float)t->height - 0.5f;
    float fx = floor(x), fy = floor(y);
    float ax = x - fx, ay = y - fy;
    int ix = (int)fx, iy = (int)fy;
    float f00 = luminance(tex_texel(sc, t, ix, iy)), f10 = luminance(tex_texel(sc, t, ix + 1, iy));
    float f01 = luminance(tex_texel(sc, t, ix, iy + 1)), f11 = luminance(tex_texel(sc, t, ix + 1, iy + 1));
    float dfx = ((1.0f - ay) * (f10 - f00) + ay * (f11 - f01)) * (float)t->width;    /* d / du' */
    float dfy = ((1.0f - ax) * (f01 - f00) + ax * (f11 - f10)) * (float)t->height;   /* d / dv' */
    return (float2)(dfx * t->to_uv[0] + dfy * t->to_uv[3], dfx * t->to_uv[1] + dfy * t->to_uv[4]);
}

/* A reflectance parameter: texture ti if set, else the constant c. */
MLT_INLINE float3 tex_or_const(const SceneData* sc, uint ti, __global const float* c, float2 uv)
{
    return ti != NULL_INDEX ? tex_eval(sc, ti, uv) : garr3(c);
}

#endif
