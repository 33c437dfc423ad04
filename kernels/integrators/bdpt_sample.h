/* BDPT's samples (integrators/bdpt.h) per pixel, shared by its kernels (integrators/bdpt.cl)
 * and a hooked program's (mlt's chain lengths, integrators/mlt_side.cl). Needs
 * common/splat.h and integrators/bdpt.h.
 *
 * The length hook: the weight of a contribution in the per-length sums (out_len) that
 * normalise the Metropolis integrators. A program that counts only a share of path space
 * defines MLT_BDPT_LENGTH_HOOK before including this file, and with it
 *   MLT_BDPT_LENGTH_PARAMS/ARGS  its extra parameters of bdpt_pixel_sample and
 *                                bdpt_trace_pixel (each with a leading comma);
 *   MLT_BDPT_LENGTH_NEEDS_Q      nonzero where the weight needs the emitter vertex that
 *                                strategy s = 1 samples;
 *   bdpt_length_weight(sc, time, cam, t, light, s MLT_BDPT_LENGTH_ARGS)  the weight of the
 *                                path cam[0 .. t) followed by light[s - 1] .. light[0] at the
 *                                sample's time (s = 1: light is that emitter vertex); 0 leaves
 *                                it out.
 * Without it (below), every contribution counts fully. */
#ifndef MLT_BDPT_SAMPLE_H
#define MLT_BDPT_SAMPLE_H

#ifndef MLT_BDPT_LENGTH_HOOK
#define MLT_BDPT_LENGTH_PARAMS
#define MLT_BDPT_LENGTH_ARGS
#define MLT_BDPT_LENGTH_NEEDS_Q 0
MLT_INLINE float bdpt_length_weight(const SceneData* sc, float time, const PathVertex* cam, uint t,
                                    const PathVertex* light, uint s)
{
    (void)sc; (void)time; (void)cam; (void)t; (void)light; (void)s;
    return 1.0f;
}
#endif

/* -D MLT_BDPT_ONLY_S=s or MLT_BDPT_ONLY_T=t (tests): only the strategies with that many
 * light (camera) vertices, unweighted: for t = 1 pure light tracing, for s = 1 path tracing
 * by next-event estimation alone, for s = 0 path tracing by hitting emitters alone. Each is
 * an unbiased estimator of the image (where it can sample the paths) on its own. */
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
MLT_INLINE int bdpt_strategy_on(uint s, uint t)
{
#ifdef MLT_BDPT_ONLY_S
    if (s != (uint)MLT_BDPT_ONLY_S) return 0;
#endif
#ifdef MLT_BDPT_ONLY_T
    if (t != (uint)MLT_BDPT_ONLY_T) return 0;
#endif
    return 1;
}
#endif

/* Per-strategy images (the strategies setting): strategies of up to BDPT_STRAT_K segments.
 * Camera-side strategy (s, t >= 2) of k = s + t - 1 segments has index k (k - 1) / 2 + s;
 * out_strat holds, per index, a weighted and an unweighted rgb sum per pixel. */
#define BDPT_STRAT_K (MLT_BDPT_MAX_DEPTH < 6 ? MLT_BDPT_MAX_DEPTH : 6)
#define BDPT_N_STRAT (BDPT_STRAT_K * (BDPT_STRAT_K + 1) / 2)

/* One BDPT sample of pixel gid: its camera-side estimate goes to out_cam, its light-tracing
 * splats to out_splat (unweighted copies to out_splat_uw and per-strategy sums to out_strat
 * when those are given; when out_len is given, the luminance of all its contributions per
 * path length k = 1 .. MLT_BDPT_MAX_DEPTH at out_len[MLT_BDPT_MAX_DEPTH * sample + k - 1]:
 * averaged over the samples, the image of length k integrated over the film, which
 * normalises mmlt and mlt; each contribution weighted by len_g at its pixel when len_g is
 * given: the integral of a target g(pixel) Y(f), integrators/path_space.cl; and by the length
 * hook's weight). Returns the number of non-finite contributions dropped. */
MLT_INLINE uint bdpt_pixel_sample(const SceneData* sc, float4 world, uint key, uint gid, uint index,
                                  size_t sample, uint max_depth, uint rr_depth,
                                  PathVertex* cam, PathVertex* light,
                                  __global float* out_cam, __global float* out_splat,
                                  __global float* out_strat, __global float* out_splat_uw,
                                  __global float* out_len, __global const float* len_g MLT_BDPT_LENGTH_PARAMS)
{
    uint w = sc->cam->width, npix = w * sc->cam->height;
    float2 origin = (float2)((float)(gid % w), (float)(gid / w));
    uint bad = 0u;
    int hide = sc->cam->hide_emitters != 0u;
    Pss ps = pss_independent(key, gid, index);
    BdLayout lay = bd_layout(BD_FIXED_DIMS, BDPT_CAM_CAP, BDPT_LIGHT_CAP);
    float u[BD_FIXED_DIMS];                       /* film (2), lens (2), time */
    pss_get_n(&ps, BD_FILM_X, BD_FIXED_DIMS, u);
    float2 film = origin + (float2)(u[BD_FILM_X], u[BD_FILM_X + 1u]);
    float time = u[BD_TIME];
    uint nc = bdpt_camera_subpath(sc, &ps, &lay, film, (float2)(u[BD_LENS_U], u[BD_LENS_U + 1u]), time, max_depth,
                                  rr_depth, cam);
    uint nl = bdpt_light_subpath(sc, &ps, &lay, world, time, max_depth, rr_depth, light);
    MisPrefix pre;
    mis_prefix(sc, cam, nc, light, nl, time, &pre);
#ifdef MLT_BDPT_MANIFOLD_NEE
    BdmfLight bml;
    bdmf_light_init(sc, light, nl, time, &bml);
#endif
    __global float* splats = out_splat + MLT_SPLAT_FLOATS * BDPT_LIGHT_CAP * sample;
    __global float* splats_uw = out_splat_uw ? out_splat_uw + MLT_SPLAT_FLOATS * BDPT_LIGHT_CAP * sample : 0;
    for (uint s = 0u; s < BDPT_LIGHT_CAP; ++s) {
        splat_clear(splats, s);
        if (splats_uw) splat_clear(splats_uw, s);
    }
    float3 L = (float3)(0.0f);
    float len_lum[MLT_BDPT_MAX_DEPTH];
    for (uint k = 0u; k < (uint)MLT_BDPT_MAX_DEPTH; ++k) len_lum[k] = 0.0f;
    for (uint t = 1u; t <= nc; ++t) {
#ifdef MLT_BDPT_MANIFOLD_NEE
        {   /* the manifold strategy from cam[t - 1] (integrators/bdpt_manifold.h), recorded as s = 1's */
            float wm;
            uint km;
            float3 c = bdmf_connect(sc, &ps, &lay, world, time, cam, t, light, max_depth, &wm, &km);
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
            wm = bdpt_strategy_on(1u, t) && max3(c) > 0.0f ? 1.0f : 0.0f;
#endif
            if (wm > 0.0f && (!is_finite3(c) || !mlt_isfinite(wm))) ++bad;
            else if (wm > 0.0f) {
                L += c * wm;
                len_lum[km - 1u] += (len_g ? len_g[gid] : 1.0f) * luminance(fmax(c * wm, (float3)(0.0f)));
                if (out_strat && km <= (uint)BDPT_STRAT_K) {
                    __global float* q = out_strat + 3u * ((size_t)(km * (km - 1u) / 2u + 1u) * npix + gid);
                    __global float* q_uw = q + 3u * (size_t)BDPT_N_STRAT * npix;
                    q[0] += c.x * wm; q[1] += c.y * wm; q[2] += c.z * wm;
                    q_uw[0] += c.x; q_uw[1] += c.y; q_uw[2] += c.z;
                }
            }
        }
#endif
        for (uint s = 0u; s <= nl; ++s) {
            uint segments = s + t - 1u;
            if (segments < 1u || segments > max_depth || (s == 1u && t == 1u)) continue;
            if (hide && s == 0u && t == 2u) continue;
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
            if (!bdpt_strategy_on(s, t)) continue;
#endif
            float weight;
            float2 film_s = film;
            PathVertex q;                              /* s = 1: the emitter vertex sampled */
            float3 c = bdpt_connect(sc, &ps, &lay, world, time, cam, t, light, s, &pre, &weight, &film_s,
                                    MLT_BDPT_LENGTH_NEEDS_Q ? &q : 0);
#ifdef MLT_BDPT_MANIFOLD_NEE
            if (weight > 0.0f) weight = bdmf_reweigh(sc, &ps, &lay, world, time, cam, t, light, s, &bml, max_depth, weight);
#endif
#if defined(MLT_BDPT_ONLY_S) || defined(MLT_BDPT_ONLY_T)
            weight = max3(c) > 0.0f ? 1.0f : 0.0f;      /* unweighted; c is 0 where blocked */
#endif
            if (!(weight > 0.0f)) continue;
            if (!is_finite3(c) || !mlt_isfinite(weight)) { ++bad; continue; }
            float g = len_g ? len_g[t == 1u ? camera_film_pixel(sc->cam, film_s) : gid] : 1.0f;
            float h = bdpt_length_weight(sc, time, cam, t, s == 1u ? &q : light, s MLT_BDPT_LENGTH_ARGS);
            if (h > 0.0f) len_lum[segments - 1u] += g * h * luminance(fmax(c * weight, (float3)(0.0f)));
            if (t == 1u) {
                splat_write(splats, s - 1u, film_s, c * weight);
                if (splats_uw) splat_write(splats_uw, s - 1u, film_s, c);
            } else {
                L += c * weight;
                if (out_strat && segments <= (uint)BDPT_STRAT_K) {
                    uint idx = segments * (segments - 1u) / 2u + s;
                    __global float* q = out_strat + 3u * ((size_t)idx * npix + gid);
                    __global float* q_uw = q + 3u * (size_t)BDPT_N_STRAT * npix;
                    q[0] += c.x * weight; q[1] += c.y * weight; q[2] += c.z * weight;
                    q_uw[0] += c.x; q_uw[1] += c.y; q_uw[2] += c.z;
                }
            }
        }
    }
    if (is_finite3(L)) splat_write(out_cam, sample, film, L);
    else { ++bad; splat_clear(out_cam, sample); }
    if (out_len)
        for (uint k = 0u; k < (uint)MLT_BDPT_MAX_DEPTH; ++k) out_len[(size_t)MLT_BDPT_MAX_DEPTH * sample + k] = len_lum[k];
    return bad;
}

/* All `spp` samples of work-item lid's pixel pixel_base + lid (all three kernels), stored at
 * sample k * pixel_count + lid; non-finite ones counted. */
MLT_INLINE void bdpt_trace_pixel(const SceneData* sc, uint lid, uint pixel_base, uint pixel_count, float4 world,
                                 uint seed, uint sample_base, uint spp, uint max_depth, uint rr_depth,
                                 __global float* out_cam, __global float* out_splat, __global float* out_strat,
                                 __global float* out_splat_uw, __global float* out_len, __global const float* len_g
                                 MLT_BDPT_LENGTH_PARAMS, __global uint* n_nonfinite)
{
    uint npix = sc->cam->width * sc->cam->height, gid = pixel_base + lid;
    if (lid >= pixel_count || gid >= npix) return;
    uint key = rng_key(seed, MLT_RNG_BDPT), bad = 0u;
    PathVertex cam[BDPT_CAM_CAP];
    PathVertex light[BDPT_LIGHT_CAP];
    for (uint k = 0u; k < spp; ++k)
        bad += bdpt_pixel_sample(sc, world, key, gid, sample_base + k, (size_t)k * pixel_count + lid, max_depth,
                                 rr_depth, cam, light, out_cam, out_splat, out_strat, out_splat_uw, out_len, len_g
                                 MLT_BDPT_LENGTH_ARGS);
    if (bad) atomic_add(n_nonfinite, bad);
}

#endif
