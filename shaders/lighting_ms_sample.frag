// lighting_ms_sample.frag — MSAA pass 2: gl_SampleID makes this run per sample (SV_SampleIndex in
// the talk's bonus slide), so edge pixels get each sample's own surface, light and shadow — no
// bright halo at shadowed silhouettes.
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#define PER_SAMPLE 1
#include "lighting_body.glsl"
