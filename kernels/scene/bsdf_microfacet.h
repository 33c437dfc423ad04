/* TEMPORARY: replaced by the roughconductor implementation. */
#ifndef MLT_BSDF_MICROFACET_H
#define MLT_BSDF_MICROFACET_H
#define MLT_MICROFACET_BECKMANN 0u
#define MLT_MICROFACET_GGX 1u
MLT_INLINE float3 roughconductor_eval(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float3 wo, float* pdf_w) { *pdf_w = 0.0f; return (float3)(0.0f); }
MLT_INLINE BsdfSample roughconductor_sample(const SceneData* sc, __global const Material* m, float2 uv, float3 wi, float2 u) { return bsdf_sample_none(); }
#endif
