// settings.glsl: every build setting, in one place (lygia's "options:" block).
// provides: the BP_* defines below, each overridable from the header
// uses: nothing
//
// Tests, sweeps and `--define NAME=VALUE` inject values instead of editing files;
// bloom_passage/settings.py reads this block (name, default, kind, range, meaning from each
// #define line), so Python accepts exactly these names and ranges, and writes a float
// setting as a float. Kinds:
//   float LO..HI, int LO..HI   a value in that range
//   addition   one of the march's five additions to the article's (docs/march.md):
//              on by default; all five at 0 give the article's march
//   variant    brings back a failure the article met, so a test can show its check catches
//              it (SPEC §11); off by default
//   switch     any other on/off setting
// Every switch is 0 (off) or 1 (on) and is read as `!= 0`: =0 always means off.

// ---------------------------------------------------------------- SPEC §8 the march
#ifndef BP_STEP_FACTOR
#define BP_STEP_FACTOR 0.60       // float 0.05..2: scale on proximity estimates (article: 0.85 breaks, 0.60 clean)
#endif
#ifndef BP_MIN_STEP
#define BP_MIN_STEP 0.007         // float 0.0005..0.5: shortest step, m (7 mm, below the petal sheet's FWHM)
#endif
#ifndef BP_MAX_STEP
#define BP_MAX_STEP 1.60          // float 0.01..10: longest step, m
#endif
#ifndef BP_STEP_CONE
#define BP_STEP_CONE 1.0          // float 0.1..1: the pixel cone the march's step floor follows, as a share of the pixel's
#endif
#ifndef BP_MAX_STEPS
#define BP_MAX_STEPS 128          // int 1..100000: hard cap on iterations per ray
#endif
#ifndef BP_T_MIN
#define BP_T_MIN 0.012            // float 0..0.5: early exit once transmittance is below this (the article's; BP_COARSE_INTERIOR's below)
#endif
#ifndef BP_MAX_DIST
#define BP_MAX_DIST 20.0          // float 0.5..1000: ray length, m (fog exp(-0.008 d^2) is 0.96 at 20 m)
#endif
#ifndef BP_OPTICAL_STEP
#define BP_OPTICAL_STEP 0.35      // float 0.01..10: optical depth allowed per step inside material (the article's; BP_COARSE_INTERIOR's below)
#endif
#ifndef BP_SIGMA_MATERIAL
#define BP_SIGMA_MATERIAL 0.025   // float 0.0001..100: extinction above which a sample is material
#endif
#ifndef BP_FIXED_STEP
#define BP_FIXED_STEP 0.0         // float 0..2: > 0 marches uniformly with that step, m (the sweep's reference)
#endif
#ifndef BP_INTERIOR_OPTICAL_STEP
#define BP_INTERIOR_OPTICAL_STEP 1.0  // float 0.01..10: with BP_COARSE_INTERIOR, the optical depth allowed per step inside material
#endif
#ifndef BP_INTERIOR_T_MIN
#define BP_INTERIOR_T_MIN 0.05    // float 0..0.5: with BP_COARSE_INTERIOR, the transmittance below which a ray ends
#endif
#ifndef BP_FOG_CONE_MAX
#define BP_FOG_CONE_MAX 8.0       // float 1..64: most the fog may widen the pixel cone (BP_FOG_CONE)
#endif
#ifndef BP_NEIGHBOUR_SECOND_PASS
#define BP_NEIGHBOUR_SECOND_PASS 1 // switch: the neighbour sector's detailed head, where a point needs it, in a second pass of the march (the same frames; 0: beside the own head in every evaluation, which llvmpipe pays in full; docs/march.md)
#endif

// ---------------------------------------------------------------- the march's additions
#ifndef BP_EXACT_BOUNDS
#define BP_EXACT_BOUNDS 1         // addition: true bounds (spheres, capsule, cell planes, wall gap / L) step in full
#endif
#ifndef BP_BLOOM_HEAD_BOUND
#define BP_BLOOM_HEAD_BOUND 1     // addition: head bounds follow the bloom (0: the article's one-size 0.60 m sphere)
#endif
#ifndef BP_CONE_THIN_GUARD
#define BP_CONE_THIN_GUARD 1      // addition: the pixel-cone floor may not step past a petal or sepal sheet
#endif
#ifndef BP_FOG_CONE
#define BP_FOG_CONE 1             // addition: widen the pixel cone by 1/fog (detail the fog hides needs no samples)
#endif
#ifndef BP_COARSE_INTERIOR
#define BP_COARSE_INTERIOR 1      // addition: inside material, steps of BP_INTERIOR_OPTICAL_STEP and an end at BP_INTERIOR_T_MIN (detail behind a surface needs few samples; docs/march.md)
#endif

// ---------------------------------------------------------------- "Motion that holds still"
#ifndef BP_PREFILTER
#define BP_PREFILTER 1            // switch: fade procedural detail finer than the pixel footprint to its mean
#endif
#ifndef BP_TAA
#define BP_TAA 1                  // switch: temporal accumulation (jitter, reprojection, clip, rejection)
#endif
#ifndef BP_MOTION_BLUR
#define BP_MOTION_BLUR 1          // switch: blur along each pixel's screen motion over the shutter
#endif
#ifndef BP_TAA_JITTER_IN_FLIGHT
#define BP_TAA_JITTER_IN_FLIGHT 0 // switch: jitter while the camera moves too (measured worse: docs/motion.md#the-measurements)
#endif
#ifndef BP_TAA_UPSAMPLE
#define BP_TAA_UPSAMPLE 1         // int 1..4: temporal upsampling: the march draws one pixel of each N x N block per frame, in turn, and the resolve fills the rest (2: a quarter of the rays; see docs/motion.md)
#endif
#ifndef BP_TAA_HISTORY_SCALE
#define BP_TAA_HISTORY_SCALE 1    // int 1..2: the history at this many texels per output pixel side: each march sample is kept in the texel it falls in, visiting them in turn, and the output is their mean (2: a 2x2 supersample; see docs/motion.md)
#endif
#ifndef BP_TAA_UNSAMPLED_WEIGHT
#define BP_TAA_UNSAMPLED_WEIGHT 0.15 // float 0..1: with upsampling or a render scale below 1, the new frame's weight where it did not sample the pixel (its interpolation), as a share of a sampled pixel's (0.15: docs/motion.md#the-render-scale-and-the-historys-grid-scale-bp_taa_history_scale)
#endif
#ifndef BP_TAA_STEP_CONE
#define BP_TAA_STEP_CONE 0.6      // float 0.1..1: BP_STEP_CONE of the temporal pipeline's march in flight (its mean, with BP_TAA_CONE_JITTER)
#endif
#ifndef BP_TAA_CONE_JITTER
#define BP_TAA_CONE_JITTER 0.0    // float 0..0.9: in flight the cone is BP_TAA_STEP_CONE x (1 +- this), a new value each frame, so the march's samples move and the history averages their error (measured: cheaper for the picture at 160x90, more pops at 96x54; docs/motion.md)
#endif
#ifndef BP_TAA_FLOWER_MOTION
#define BP_TAA_FLOWER_MOTION 1    // switch: motion vectors follow the flowers' bloom and sway, not the camera alone
#endif
#ifndef BP_TAA_ALPHA
#define BP_TAA_ALPHA 0.5          // float 0.01..1: least weight of the new frame where a pixel moves BP_TAA_ALPHA_MOTION or more
#endif
#ifndef BP_TAA_ALPHA_SLOW
#define BP_TAA_ALPHA_SLOW 0.15    // float 0.01..1: the same where it does not move (rising smoothly to BP_TAA_ALPHA)
#endif
#ifndef BP_TAA_ALPHA_MOTION
#define BP_TAA_ALPHA_MOTION 1.0   // float 0.01..100: screen motion per frame, px, from which the new frame weighs BP_TAA_ALPHA
#endif
#ifndef BP_TAA_ALPHA_STILL
#define BP_TAA_ALPHA_STILL 0.015625 // float 0.001..1: least weight of the new frame while camera and clock hold still (1/64)
#endif
#ifndef BP_TAA_CLIP_GAMMA
#define BP_TAA_CLIP_GAMMA 2.0     // float 0.25..8: history clipped to mean +- gamma sigma of the new neighbourhood (not while held)
#endif
#ifndef BP_TAA_HELD_STEP
#define BP_TAA_HELD_STEP 0.5      // float 0.1..1: the march's steps scaled by this while camera and clock hold still
#endif
#ifndef BP_TAA_REJECT_DEPTH
#define BP_TAA_REJECT_DEPTH 0.1   // float 0.001..10: history rejected where the depth seen differs by this share
#endif
#ifndef BP_BLUR_TAPS
#define BP_BLUR_TAPS 12           // int 2..64: samples along the motion per pixel
#endif

// ---------------------------------------------------------------- SPEC §11 failure variants
#ifndef BP_RAW_CELL_IDS
#define BP_RAW_CELL_IDS 0         // variant: raw angular cell ids, so the atan branch cut splits flowers
#endif
#ifndef BP_NO_SECTOR_NEIGHBOUR
#define BP_NO_SECTOR_NEIGHBOUR 0  // variant: one angular sector per point, so corollas are clipped at sector planes
#endif
#ifndef BP_NO_PETAL_NEIGHBOUR
#define BP_NO_PETAL_NEIGHBOUR 0   // variant: one petal per angular slot, so petals are clipped at their sector lines
#endif
#ifndef BP_NEAREST_SINGLE_START
#define BP_NEAREST_SINGLE_START 0 // variant: Newton from a height guess alone, which lands on the wrong branch
#endif
#ifndef BP_WALL_STEP_LOCAL_EDGE
#define BP_WALL_STEP_LOCAL_EDGE 0 // variant: the article's pre-fix wall step (local wallEdge, not its largest)
#endif
#ifndef BP_EVEN_PETAL_COUNTS
#define BP_EVEN_PETAL_COUNTS 0    // variant: the article's 28 + 2 floor(4 xi) ray petals (28..34, even only)
#endif
#ifndef BP_ARTICLE_RELEASES
#define BP_ARTICLE_RELEASES 0     // variant: the article's releases (tip/hinge 3.57 at bud, 1.00 at full bloom)
#endif
#ifndef BP_SINGLE_FAMILY_FLORETS
#define BP_SINGLE_FAMILY_FLORETS 0 // variant: the article's disc texture, one spiral family of 13 (cos(76 rn - 13 angle))
#endif
#ifndef BP_ESTIMATED_HEAD_STEPS
#define BP_ESTIMATED_HEAD_STEPS 0 // variant: petal, core and calyx step by the article's estimates (Newton distance, ellipsoid), not bounds
#endif
#ifndef BP_TAA_NO_REPROJECTION
#define BP_TAA_NO_REPROJECTION 0  // variant: history read at the same pixel, not where the point was (smears)
#endif
#ifndef BP_TAA_NO_CLIP
#define BP_TAA_NO_CLIP 0          // variant: history not clipped to the new neighbourhood (ghosts)
#endif
#ifndef BP_TAA_NO_REJECT
#define BP_TAA_NO_REJECT 0        // variant: history kept where the previous frame saw something else (ghosts)
#endif
#ifndef BP_TAA_NO_NAN_GUARD
#define BP_TAA_NO_NAN_GUARD 0     // variant: a NaN or Inf may enter the history (and stays there)
#endif

// ---------------------------------------------------------------- outputs
#ifndef BP_DEBUG_OUTPUT
#define BP_DEBUG_OUTPUT 0         // switch: render.frag writes how each ray went to a second float target
#endif
#ifndef BP_TEMPORAL_OUTPUT
#define BP_TEMPORAL_OUTPUT 0      // switch: render.frag feeds the temporal passes (float colour, motion, depth)
#endif
