// head.glsl: SPEC §5 the head's parts besides the petals: the calyx's sepal shell and the
// floret core, their sizes as the head blooms.
// provides: SHELL_HALF CALYX_* CORE_* HEAD_BOUND_MARGIN calyxRadii coreRadii
// uses: flower.glsl (Flower), common.glsl (gCubic)

const float SHELL_HALF = 0.007;             // half thickness of the sepal shell
const float CALYX_DROP = 0.035;             // the calyx ellipsoid's centre, below the head centre
const float CALYX_HEIGHT = 0.085;
const float CORE_LIFT = 0.012;              // the floret dome's centre, above the head centre
const float CORE_HEIGHT_BUD = 0.030;
const float CORE_HEIGHT_OPEN = 0.050;
const float CORE_EDGE = 0.006;              // the core's density fades over +-6 mm of its ellipsoid
const float CALYX_SHELL_EDGE = 0.003;       // the sepal shell's density fades over +-3 mm of it
// The sepals' rim, above the calyx centre: mix(CALYX_RIM_LOW, CALYX_RIM_HIGH - CALYX_RIM_CLOSE O,
// lobe), faded over +-CALYX_RIM_EDGE.
const float CALYX_RIM_LOW = -0.012;
const float CALYX_RIM_HIGH = 0.045;
const float CALYX_RIM_CLOSE = 0.03;
const float CALYX_RIM_EDGE = 0.006;
const float HEAD_BOUND_MARGIN = 0.01;

vec3 calyxRadii(Flower fl) {
    float across = fl.inflation * 0.95 + fl.baseRadius;
    return vec3(across, CALYX_HEIGHT, across) * mix(1.0, 1.25, fl.open);
}

vec3 coreRadii(Flower fl) {
    float coreR = fl.coreRadius * mix(0.45, 1.0, gCubic(fl.open));
    return vec3(coreR, mix(CORE_HEIGHT_BUD, CORE_HEIGHT_OPEN, fl.open), coreR);
}
