/* What the pairwise path-space test kernels (path_space_balance_test.cl, manifold_walk_test.cl)
 * start with. Needs integrators/path_space.cl and a kernel taking the arguments n_chains,
 * n_iter, iter_base, out, chain_n, verts, aos, chain_time, world, short_edge. */
#ifndef MLT_PATH_SPACE_TEST_H
#define MLT_PATH_SPACE_TEST_H

/* Work-item gid takes chain c = gid / n_iter at iteration it = iter_base + gid % n_iter:
 * zeroes its NOUT outputs o[0 .. NOUT), loads the chain's path x (nx vertices: o[1]) and
 * evaluates it (log I(x): o[3], its film point: o[20], o[21]); returns where x has fewer than
 * 3 vertices or no contribution. Declares gid, c, step, chain, it, o, nx, x, y, the densities
 * pcx, plx, pcy, ply, time, fx, fy, film_x, film_y and log_Ix. */
#define PATH_SPACE_TEST_PROLOGUE(NOUT)                                                                     \
    uint gid = get_global_id(0);                                                                           \
    if (gid >= n_chains * n_iter) return;                                                                  \
    MLT_TARGET_SETUP                                                                                       \
    uint c = gid / n_iter, step = gid % n_iter;                                                            \
    uint chain = c, it = iter_base + step;                                                                 \
    __global float* o = out + (size_t)(NOUT) * gid;                                                        \
    for (uint q = 0u; q < (NOUT); ++q) o[q] = 0.0f;                                                        \
    int nx = (int)chain_n[c];                                                                              \
    o[1] = (float)nx;                                                                                      \
    if (nx < 3) return;                                                                                    \
    PathVertex x[PATH_SPACE_MAX_V], y[PATH_SPACE_MAX_V];                                                   \
    float pcx[PATH_SPACE_MAX_V], plx[PATH_SPACE_MAX_V], pcy[PATH_SPACE_MAX_V], ply[PATH_SPACE_MAX_V];      \
    path_space_load(verts, aos, c, n_chains, x, nx);                                                       \
    float time = chain_time[c];                                                                            \
    LogRgb fx, fy;                                                                                         \
    float2 film_x = (float2)(0.0f), film_y = (float2)(0.0f);                                               \
    float log_Ix = path_space_eval(&sc, world, short_edge, time, x, nx, &fx, &film_x, pcx, plx)            \
                       ? logrgb_log_I(&fx) : PATH_SPACE_NEG_INF;                                           \
    o[3] = log_Ix; o[20] = film_x.x; o[21] = film_x.y;                                                     \
    if (log_Ix == PATH_SPACE_NEG_INF) return;

#endif
