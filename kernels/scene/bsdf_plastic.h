/* TEMPORARY: replaced by the plastic implementation. */
#ifndef MLT_BSDF_PLASTIC_H
#define MLT_BSDF_PLASTIC_H
MLT_INLINE float3 plastic_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo, float* pdf_w) { *pdf_w = 0.0f; return (float3)(0.0f); }
MLT_INLINE BsdfSample plastic_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float u_lobe, float2 u) { return bsdf_sample_none(); }
#endif
