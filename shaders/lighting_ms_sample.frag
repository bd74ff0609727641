// lighting_ms_sample.frag — the all-samples reference of MSAA lighting (tests, bench): gl_SampleID
// makes this run per sample (SV_SampleIndex in the talk's bonus slide) over every pixel, so each
// sample gets its own surface, light and shadow. Pass 2 (lighting_edges.comp) does the same for
// the samples of edge pixels only.
#version 450
#extension GL_GOOGLE_include_directive : require
#define MSAA 1
#define PER_SAMPLE 1
#include "lighting_body.glsl"
