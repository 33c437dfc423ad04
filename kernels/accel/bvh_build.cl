/* Binned-SAH BVH build on the device, one launch per tree level (host driver:
 * mltcl/accel/bvh_device.py). The same algorithm and decisions as the numpy builder
 * (mltcl/accel/bvh.py): per node, MLT_BUILD_BINS centroid bins per axis, cost traversal 1 +
 * intersection 1, leaves of up to max_leaf always, up to max_sah_leaf when splitting costs
 * more; a median split along the widest centroid axis where no bin split separates the
 * primitives or the depth budget runs out.
 *
 * Every open node of a level is one work-item. It owns its contiguous range
 * [start, start + count) of the primitive boxes (lo.w holds the primitive id's bits; the
 * split point is the box centre) and
 * reads its record (4 float4: box min, max; centroid min, max) at rec[open_rec[gid]]. It
 * bins its primitives, picks the split and partitions the range stably from src into dst,
 * writing its children's records at child_rec[2 gid], [2 gid + 1]; a leaf writes its
 * primitive ids into prim_index instead. split_out[gid] = (mode, left count). The host
 * turns those into the next level's open nodes (ids breadth first, left child first), so
 * the tree is the same on every run. */
#include "common/portable.h"

#ifndef MLT_BUILD_BINS
#define MLT_BUILD_BINS 16
#endif

/* PoCL 3.0 calls fmin / fmax / isinf out of line (kernels/geometry/bvh_wide.h): component-wise
 * ?: instead (no NaN can occur: boxes are finite or the +-MLT_INF of an empty union) */
#define BMIN(a, b) ((a) < (b) ? (a) : (b))
#define BMAX(a, b) ((a) > (b) ? (a) : (b))

#define SPLIT_LEAF 0
#define SPLIT_BINS 1
#define SPLIT_MEDIAN 2

MLT_INLINE float axis_of(float4 v, int a) { return a == 0 ? v.x : (a == 1 ? v.y : v.z); }

/* area of a box, its extents scaled by inv (boxes relative to the node keep costs finite) */
MLT_INLINE float scaled_area(float4 lo, float4 hi, float inv)
{
    float4 d = BMAX(hi - lo, (float4)(0.0f)) * inv;
    return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
}

/* 0.5 lo + 0.5 hi: both halves exact and one rounding, so (but for double rounding in the
 * numpy builder's float64 sum) the centroid the numpy builder uses */
MLT_INLINE float4 centre(float4 l, float4 h) { return 0.5f * l + 0.5f * h; }

/* the areas of three boxes, given as lanes: x0/x1 their min/max x, ... (scaled by inv) */
MLT_INLINE float4 lanes_area(float4 x0, float4 x1, float4 y0, float4 y1, float4 z0, float4 z1, float inv)
{
    float4 dx = BMAX(x1 - x0, (float4)(0.0f)) * inv;
    float4 dy = BMAX(y1 - y0, (float4)(0.0f)) * inv;
    float4 dz = BMAX(z1 - z0, (float4)(0.0f)) * inv;
    return 2.0f * (dx * dy + dy * dz + dz * dx);
}

MLT_INLINE int bin_of(float c, float cmin, float scale)
{
    float t = BMIN((c - cmin) * scale, (float)(MLT_BUILD_BINS - 1));
    return (int)t;
}

/* in-place nth_element on centroid axis a over [first, last]: afterwards element k has the
 * key it would have in sorted order, none before it is larger and none after it smaller */
MLT_INLINE float key_of(__global const float4* lo, __global const float4* hi, int i, int a)
{
    return axis_of(centre(lo[i], hi[i]), a);
}

MLT_INLINE void select_kth(__global float4* lo, __global float4* hi, int first, int last, int k, int a)
{
    while (last > first) {
        int m = first + (last - first) / 2;
        float pivot = key_of(lo, hi, m, a);
        int i = first, j = last;
        while (i <= j) {               /* Hoare: [first, j] <= pivot <= [i, last] */
            while (key_of(lo, hi, i, a) < pivot) i++;
            while (key_of(lo, hi, j, a) > pivot) j--;
            if (i <= j) {
                float4 t0 = lo[i]; lo[i] = lo[j]; lo[j] = t0;
                float4 t1 = hi[i]; hi[i] = hi[j]; hi[j] = t1;
                i++;
                j--;
            }
        }
        if (k <= j) last = j;
        else if (k >= i) first = i;
        else return;
    }
}

/* open node gid of the level (the kernel's parameters, as declared) */
MLT_INLINE void build_node(uint gid, MLT_KARGS_bvh_build_level)
{
    uint start = open_start[gid], count = open_count[gid], id = open_id[gid];
    uint end = start + count;
    __global const float4* r = rec + 4 * open_rec[gid];
    float4 nlo = r[0], nhi = r[1], cmin = r[2], cmax = r[3];
    node_lo[id] = nlo;
    node_hi[id] = nhi;

    int mode = SPLIT_LEAF, best_axis = 0, best_bin = 0;
    uint best_left = 0;
    float best_cost = INFINITY, best_cmin = 0.0f, best_scale = 0.0f;
    if (count > max_leaf) {
        float4 ext4 = cmax - cmin;
        float ext[3] = {ext4.x, ext4.y, ext4.z};
        float cm[3] = {cmin.x, cmin.y, cmin.z};
        float scale[3];
        for (int a = 0; a < 3; a++)
            scale[a] = ext[a] > 0.0f ? BMIN((float)MLT_BUILD_BINS / ext[a], 1e37f) : 0.0f;
        float4 box_ext = nhi - nlo;
        float span = BMAX(BMAX(box_ext.x, box_ext.y), box_ext.z);
        float inv = span > 0.0f ? 1.0f / span : 1.0f;

        float4 blo[3 * MLT_BUILD_BINS], bhi[3 * MLT_BUILD_BINS];
        uint bcnt[3 * MLT_BUILD_BINS];
        for (int b = 0; b < 3 * MLT_BUILD_BINS; b++) {
            blo[b] = (float4)(MLT_INF); bhi[b] = (float4)(-MLT_INF); bcnt[b] = 0;
        }
        for (uint i = start; i < end; i++) {
            float4 l = lo[i], h = hi[i], c = centre(l, h);
            int b0 = bin_of(c.x, cm[0], scale[0]);
            int b1 = MLT_BUILD_BINS + bin_of(c.y, cm[1], scale[1]);
            int b2 = 2 * MLT_BUILD_BINS + bin_of(c.z, cm[2], scale[2]);
            blo[b0] = BMIN(blo[b0], l); bhi[b0] = BMAX(bhi[b0], h); bcnt[b0]++;
            blo[b1] = BMIN(blo[b1], l); bhi[b1] = BMAX(bhi[b1], h); bcnt[b1]++;
            blo[b2] = BMIN(blo[b2], l); bhi[b2] = BMAX(bhi[b2], h); bcnt[b2]++;
        }
        /* the sweeps of the three axes at once, one float4 lane per binning axis (bin
         * boxes transposed on the fly), without data-dependent branches: empty bins hold
         * inverted boxes (no-ops in the unions), and a boundary after an empty bin repeats
         * the previous boundary's cost exactly, which the strict < never takes */
        float4 right_area[MLT_BUILD_BINS];
        float4 rx0 = (float4)(MLT_INF), ry0 = rx0, rz0 = rx0, rx1 = -rx0, ry1 = rx1, rz1 = rx1;
        for (int b = MLT_BUILD_BINS - 1; b > 0; b--) {
            float4 l0 = blo[b], l1 = blo[MLT_BUILD_BINS + b], l2 = blo[2 * MLT_BUILD_BINS + b];
            float4 h0 = bhi[b], h1 = bhi[MLT_BUILD_BINS + b], h2 = bhi[2 * MLT_BUILD_BINS + b];
            rx0 = BMIN(rx0, ((float4)(l0.x, l1.x, l2.x, 0.0f))); rx1 = BMAX(rx1, ((float4)(h0.x, h1.x, h2.x, 0.0f)));
            ry0 = BMIN(ry0, ((float4)(l0.y, l1.y, l2.y, 0.0f))); ry1 = BMAX(ry1, ((float4)(h0.y, h1.y, h2.y, 0.0f)));
            rz0 = BMIN(rz0, ((float4)(l0.z, l1.z, l2.z, 0.0f))); rz1 = BMAX(rz1, ((float4)(h0.z, h1.z, h2.z, 0.0f)));
            right_area[b] = lanes_area(rx0, rx1, ry0, ry1, rz0, rz1, inv);
        }
        float4 lx0 = (float4)(MLT_INF), ly0 = lx0, lz0 = lx0, lx1 = -lx0, ly1 = lx1, lz1 = lx1;
        uint4 n_left = (uint4)(0), best_left4 = (uint4)(0);
        int4 best_bin4 = (int4)(0);
        float4 best_cost4 = (float4)(INFINITY);
        const uint4 n_all = (uint4)(count);
        for (int b = 0; b < MLT_BUILD_BINS - 1; b++) {
            float4 l0 = blo[b], l1 = blo[MLT_BUILD_BINS + b], l2 = blo[2 * MLT_BUILD_BINS + b];
            float4 h0 = bhi[b], h1 = bhi[MLT_BUILD_BINS + b], h2 = bhi[2 * MLT_BUILD_BINS + b];
            lx0 = BMIN(lx0, ((float4)(l0.x, l1.x, l2.x, 0.0f))); lx1 = BMAX(lx1, ((float4)(h0.x, h1.x, h2.x, 0.0f)));
            ly0 = BMIN(ly0, ((float4)(l0.y, l1.y, l2.y, 0.0f))); ly1 = BMAX(ly1, ((float4)(h0.y, h1.y, h2.y, 0.0f)));
            lz0 = BMIN(lz0, ((float4)(l0.z, l1.z, l2.z, 0.0f))); lz1 = BMAX(lz1, ((float4)(h0.z, h1.z, h2.z, 0.0f)));
            n_left += (uint4)(bcnt[b], bcnt[MLT_BUILD_BINS + b], bcnt[2 * MLT_BUILD_BINS + b], 0);
            float4 cost = lanes_area(lx0, lx1, ly0, ly1, lz0, lz1, inv) * convert_float4(n_left)
                          + right_area[b + 1] * convert_float4(n_all - n_left);
            int4 better = (n_left > (uint4)(0)) & (n_left < n_all) & (cost < best_cost4);
            best_cost4 = better ? cost : best_cost4;
            best_bin4 = better ? (int4)(b + 1) : best_bin4;
            best_left4 = better ? n_left : best_left4;
        }
        float axis_cost[3] = {best_cost4.x, best_cost4.y, best_cost4.z};
        int axis_bin[3] = {best_bin4.x, best_bin4.y, best_bin4.z};
        uint axis_left[3] = {best_left4.x, best_left4.y, best_left4.z};
        for (int a = 0; a < 3; a++) {
            if (ext[a] > 0.0f && axis_cost[a] < best_cost) {
                best_cost = axis_cost[a]; best_axis = a; best_bin = axis_bin[a]; best_left = axis_left[a];
                best_cmin = cm[a]; best_scale = scale[a];
            }
        }
        float a_par = scaled_area(nlo, nhi, inv);
        float split_cost = best_cost == INFINITY ? INFINITY : 1.0f + best_cost / BMAX(a_par, 1e-30f);
        bool leaf = count <= max_sah_leaf && split_cost >= (float)count;
        if (!leaf) {
            uint log2c = 32 - clz(count - 1);   /* ceil(log2(count)) for count >= 2 */
            if (best_cost == INFINITY || level + log2c + 1 >= max_depth - 1) {
                best_axis = 0;
                for (int a = 1; a < 3; a++)
                    if (ext[a] > ext[best_axis]) best_axis = a;
                best_left = count / 2;
                select_kth(lo, hi, (int)start, (int)end - 1, (int)(start + best_left), best_axis);
                mode = SPLIT_MEDIAN;
            } else {
                mode = SPLIT_BINS;
            }
        }
    }
    split_out[2 * gid + 0] = mode;
    split_out[2 * gid + 1] = best_left;
    if (mode == SPLIT_LEAF) {
        for (uint i = start; i < end; i++)
            prim_index[i] = as_uint(lo[i].w);
        return;
    }
    /* stable partition into dst, growing the children's records */
    uint mid = start + best_left, l = start, rr = mid;
    float4 llo = (float4)(MLT_INF), lhi = (float4)(-MLT_INF), lcmin = (float4)(MLT_INF), lcmax = (float4)(-MLT_INF);
    float4 rlo = llo, rhi = lhi, rcmin = lcmin, rcmax = lcmax;
    const float4 big = (float4)(MLT_INF);
    for (uint i = start; i < end; i++) {
        float4 lo_i = lo[i], hi_i = hi[i], c = centre(lo_i, hi_i);
        bool left = mode == SPLIT_MEDIAN ? i < mid : bin_of(axis_of(c, best_axis), best_cmin, best_scale) < best_bin;
        uint o = left ? l++ : rr++;
        dst_lo[o] = lo_i; dst_hi[o] = hi_i;
        llo = BMIN(llo, left ? lo_i : big); lhi = BMAX(lhi, left ? hi_i : -big);
        lcmin = BMIN(lcmin, left ? c : big); lcmax = BMAX(lcmax, left ? c : -big);
        rlo = BMIN(rlo, left ? big : lo_i); rhi = BMAX(rhi, left ? -big : hi_i);
        rcmin = BMIN(rcmin, left ? big : c); rcmax = BMAX(rcmax, left ? -big : c);
    }
    __global float4* cr = child_rec + 8 * gid;
    cr[0] = (float4)(llo.xyz, 0.0f); cr[1] = (float4)(lhi.xyz, 0.0f);
    cr[2] = (float4)(lcmin.xyz, 0.0f); cr[3] = (float4)(lcmax.xyz, 0.0f);
    cr[4] = (float4)(rlo.xyz, 0.0f); cr[5] = (float4)(rhi.xyz, 0.0f);
    cr[6] = (float4)(rcmin.xyz, 0.0f); cr[7] = (float4)(rcmax.xyz, 0.0f);
}

/* each work-item takes a contiguous run of open nodes (nodes, and so their primitive ranges
 * and records, are in memory order): on CPUs fewer work-groups than nodes (PoCL's per-group
 * overhead is ~1 us, as much as a small node's work), each reading its memory in order */
__kernel MLT_KERNEL_HINT void bvh_build_level(MLT_KARGS_bvh_build_level)
{
    uint items = get_global_size(0), g = get_global_id(0);
    uint first = (uint)(((ulong)g * n_open) / items), last = (uint)(((ulong)(g + 1) * n_open) / items);
    for (uint gid = first; gid < last; gid++)
        build_node(gid, lo, hi, open_start, open_count, open_id, open_rec, n_open, rec, level, max_leaf,
                   max_sah_leaf, max_depth, node_lo, node_hi, prim_index, split_out, dst_lo, dst_hi, child_rec);
}
