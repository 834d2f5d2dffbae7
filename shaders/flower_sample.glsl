// flower_sample.glsl: SPEC §4-§5 one flower at a point: stem, core, calyx and the two
// nearest petals' densities with their proximity terms (true bounds where they hold), and
// the commutative union of two flowers. A sample is made in two parts (flowerReach, then
// headOutside or headDetail), so a scene can tell whether a flower's head needs its detailed
// model before it pays for one (scene.glsl's second pass).
// provides: FlowerSample noFlowerSample flowerReach headOutside headDetail finishFlower
//           evaluateFlower unionFlowers floretTone
// uses: flower.glsl, placement.glsl, head.glsl, petal_shape.glsl, petal_sheet.glsl,
//       florets.glsl (discPattern), bounds.glsl, shapes.glsl, proximity.glsl,
//       materials.glsl (Components), settings.glsl (the failure variants, BP_BLOOM_HEAD_BOUND),
//       OWNER_* (manifest contract)

struct FlowerSample {
    Components comp;
    Proximity prox;
};

// No flower: nothing in it, and nothing near.
FlowerSample noFlowerSample() {
    return FlowerSample(noComponents(), noProximity());
}

// The part every point pays: fl's stem, and dHead, the distance past its head bound.
FlowerSample flowerReach(Flower fl, vec3 p, out float dHead) {
    FlowerSample fs;
    fs.comp = noComponents();
    fs.comp.flowerId = float(cellKey(fl.ring, fl.sector));
    fs.comp.open = fl.open;
    fs.prox = noProximity();

    float dStem = sdCapsule(p, fl.anchor, fl.center, STEM_RADIUS);
    fs.comp.stem = smoothstep(STEM_EDGE, -STEM_EDGE, dStem);
    float stemDist = dStem - STEM_EDGE;
    addBound(fs.prox, stemDist, stemDist, OWNER_STEM);

    dHead = length(p - fl.center) - (BP_BLOOM_HEAD_BOUND != 0 ? headBound(fl) : HEAD_RADIUS);
    return fs;
}

// Outside the head bound: d_macro = min(D_stem, max(D_head, 0)).
void headOutside(inout FlowerSample fs, float dHead) {
    addBound(fs.prox, dHead, dHead, OWNER_HEAD);
    fs.prox.thinBound = dHead;
    fs.prox.thinArticle = dHead;
}

// Within the head bound (or its detail shell): the head's detailed model, added to what
// flowerReach made of fl at p.
void headDetail(inout FlowerSample fs, Flower fl, vec3 p, float footprint) {
    float stemDist = fs.prox.bound;   // flowerReach's only bound so far: the stem's

    vec3 qh = headLocal(fl, p);
    float radialDist = length(qh.xz);
    float psi = atan(qh.z, qh.x);

    // Floret core: dome on the petal bases, growing with the bloom (SPEC §5 texture).
    vec3 coreP = qh - vec3(0.0, CORE_LIFT, 0.0);
    vec3 coreSize = coreRadii(fl);
    float dCore = sdEllipsoid(coreP, coreSize);
    fs.comp.core = smoothstep(CORE_EDGE, -CORE_EDGE, dCore);
    vec3 coreMaterial = scaledRadii(coreSize, CORE_EDGE);
    float coreBound = max(ellipsoidOutsideBound(coreP, coreMaterial), cylinderBound(coreP, coreMaterial));
    // The florets' tone matters only where the core is, and only to a sample's albedo: the
    // march reads it there (floretTone), not in every evaluation (12% of a frame on llvmpipe).
    fs.comp.discPoint = coreP.xz;
    fs.comp.discRadius = coreSize.x;

    // Calyx: five sepals, a thin cup under the head.
    vec3 calyxP = qh + vec3(0.0, CALYX_DROP, 0.0);
    vec3 calyxSize = calyxRadii(fl);
    float dShell = abs(sdEllipsoid(calyxP, calyxSize)) - SHELL_HALF;
    float lobe = 0.5 + 0.5 * cos(5.0 * psi + fl.phase);
    float rimTop = CALYX_RIM_HIGH - CALYX_RIM_CLOSE * fl.open;
    float rimHeight = mix(CALYX_RIM_LOW, rimTop, lobe);
    float rimMask = smoothstep(rimHeight + CALYX_RIM_EDGE, rimHeight - CALYX_RIM_EDGE, calyxP.y - CALYX_DROP);
    fs.comp.calyx = smoothstep(CALYX_SHELL_EDGE, -CALYX_SHELL_EDGE, dShell) * rimMask;
    float dCalyx = max(dShell - CALYX_SHELL_EDGE, calyxP.y - CALYX_DROP - rimHeight - CALYX_RIM_EDGE);
    // The shell lies between two scaled ellipsoids and below the highest rim.
    float shellReach = SHELL_HALF + CALYX_SHELL_EDGE;
    vec3 shellOuter = scaledRadii(calyxSize, shellReach);
    vec3 shellInner = calyxSize * (1.0 - shellReach / min(calyxSize.x, min(calyxSize.y, calyxSize.z)));
    float calyxBound = max(max(ellipsoidOutsideBound(calyxP, shellOuter), ellipsoidInsideBound(calyxP, shellInner)),
                           calyxP.y - CALYX_DROP - rimTop - CALYX_RIM_EDGE);

    // SPEC §4 corona: the petal of this angular cell and the neighbour on the near side,
    // gated by chi so the union is continuous across petal sector lines.
    float petalAngle = TAU / float(fl.petalCount);
    float a = psi - fl.petalRotation;
    float slot = floor((a + 0.5 * petalAngle) / petalAngle);
    float phiLocal = a - slot * petalAngle;
    int petal = wrapIndex(int(slot), fl.petalCount);
    PetalGeometry ownShape = petalGeometry(fl, petal);
    PetalSample own = petalSheet(fl, ownShape, radialDist, qh.y, phiLocal, footprint);
    float side = phiLocal >= 0.0 ? 1.0 : -1.0;
    int neighbour = wrapIndex(int(slot) + int(side), fl.petalCount);
    PetalGeometry nextShape = petalGeometry(fl, neighbour);
    PetalSample next = petalSheet(fl, nextShape, radialDist, qh.y, phiLocal - side * petalAngle, footprint);
    float chi = BP_NO_PETAL_NEIGHBOUR != 0
        ? 0.0      // failure variant: each petal clipped at its sector line
        : smootherstep01((abs(phiLocal) - NEIGHBOUR_GATE_START * petalAngle) / (NEIGHBOUR_GATE_WIDTH * petalAngle));
    float nextDensity = chi * next.density;
    bool ownWins = own.density >= nextDensity;
    PetalSample best = own;     // WebGL forbids ?: on structs
    if (!ownWins) {
        best = next;
    }
    fs.comp.petal = max(own.density, nextDensity);
    fs.comp.white = best.white;
    fs.comp.ridge = best.ridge;
    fs.comp.margin = best.margin;
    fs.comp.midrib = best.midrib;
    fs.comp.petalId = float(ownWins ? petal : neighbour);
    float dPetal = min(own.dist, next.dist);

    // Inside the detailed model: d_macro = min(D_stem, D_core, D_calyx, D_petal).
    if (BP_ESTIMATED_HEAD_STEPS != 0) {
        // failure variant: the article's estimates, which only the measured factor keeps short
        addEstimate(fs.prox, dCore - CORE_EDGE, OWNER_CORE);
        addEstimate(fs.prox, dCalyx, OWNER_CALYX);
        addEstimate(fs.prox, dPetal, OWNER_PETAL);
        fs.prox.thinEstimate = min(dCalyx, dPetal);
        fs.prox.thinArticle = fs.prox.thinEstimate;
        return;
    }
    // Every petal: the own and the neighbour each bounded in its frame; the far neighbour and
    // the others by their wedges (a petal is evaluated within 1 - NEIGHBOUR_GATE_START petal
    // angles of its centre line) and the far one by its width; and all of them within
    // coronaBound. The corona's material is the union, so the bound is the least of these,
    // raised to coronaBound, which holds for all.
    float restGap = (1.0 + NEIGHBOUR_GATE_START) * petalAngle - abs(phiLocal);
    float petalsBound = radialDist * sin(min(restGap, 0.5 * PI));
    // The far neighbour's material lies in its wedge, NEIGHBOUR_GATE_START petal angles past
    // this centre line, and within the widest half-width of any petal of its centre plane.
    float farGap = abs(phiLocal) + NEIGHBOUR_GATE_START * petalAngle;
    float widestOfAll = widestPetalHalfWidth(fl);
    petalsBound = min(petalsBound, max(radialDist * sin(min(farGap, 0.5 * PI)),
                                       radialDist * abs(sin(phiLocal + side * petalAngle)) - widestOfAll));
    // In petal material already (the sheet is above its material density): the bound is 0.
    if (fs.comp.petal > SHEET_MATERIAL_DENSITY) {
        petalsBound = 0.0;
    }
    // The cheap bounds first: each petal's own is skipped where its hull cannot beat them.
    petalsBound = petalBound(fl, ownShape, petalPlanePoint(radialDist, qh.y, phiLocal), petalsBound);
    float nextPhi = phiLocal - side * petalAngle;
    petalsBound = petalBound(fl, nextShape, petalPlanePoint(radialDist, qh.y, nextPhi), petalsBound);
    // Raising it to coronaBound is worth its cost only where the petals would set the step.
    if (petalsBound > 0.0 && petalsBound < min(min(stemDist, coreBound), calyxBound)) {
        petalsBound = max(petalsBound, coronaBound(fl, vec2(radialDist, qh.y)));
    }
    addBound(fs.prox, coreBound, dCore - CORE_EDGE, OWNER_CORE);
    addBound(fs.prox, calyxBound, dCalyx, OWNER_CALYX);
    addBound(fs.prox, petalsBound, dPetal, OWNER_PETAL);
    fs.prox.thinBound = min(calyxBound, petalsBound);
    fs.prox.thinArticle = min(dCalyx, dPetal);
}

// What flowerReach made of fl at p, finished: its detailed head, or only its head bound dHead.
void finishFlower(inout FlowerSample fs, Flower fl, vec3 p, float footprint, float dHead, bool detailed) {
    if (detailed) {
        headDetail(fs, fl, p, footprint);
    } else {
        headOutside(fs, dHead);
    }
}

// Flower fl at p. detailShell: the detailed model is evaluated within this distance outside
// a head bound as well as inside it. The renderer passes the pixel-cone width, so a ray
// passing close to a bound reads the petals' own distance, not the bound's, and is not held
// back by the thin-sheet guard of the march while it grazes an empty bound. Densities do not
// change: the bound holds the whole head. footprint: the pixel's width at p, for the
// prefilter.
FlowerSample evaluateFlower(Flower fl, vec3 p, float detailShell, float footprint) {
    float dHead;
    FlowerSample fs = flowerReach(fl, p, dHead);
    finishFlower(fs, fl, p, footprint, dHead, dHead <= detailShell);
    return fs;
}

// Commutative union of two flowers: density max, distance min, attributes of the densest.
FlowerSample unionFlowers(FlowerSample a, FlowerSample b) {
    FlowerSample o;
    o.comp.petal = max(a.comp.petal, b.comp.petal);
    bool aPetal = a.comp.petal >= b.comp.petal;
    o.comp.white = aPetal ? a.comp.white : b.comp.white;
    o.comp.ridge = aPetal ? a.comp.ridge : b.comp.ridge;
    o.comp.margin = aPetal ? a.comp.margin : b.comp.margin;
    o.comp.midrib = aPetal ? a.comp.midrib : b.comp.midrib;
    o.comp.petalId = aPetal ? a.comp.petalId : b.comp.petalId;
    o.comp.stem = max(a.comp.stem, b.comp.stem);
    o.comp.core = max(a.comp.core, b.comp.core);
    bool aCore = a.comp.core >= b.comp.core;
    o.comp.coreTone = 0.0;             // floretTone, where a sample is shaded
    o.comp.discPoint = aCore ? a.comp.discPoint : b.comp.discPoint;
    o.comp.discRadius = aCore ? a.comp.discRadius : b.comp.discRadius;
    o.comp.calyx = max(a.comp.calyx, b.comp.calyx);
    float massA = a.comp.petal + a.comp.stem + a.comp.core + a.comp.calyx;
    float massB = b.comp.petal + b.comp.stem + b.comp.core + b.comp.calyx;
    bool aOwns = massA >= massB;
    o.comp.flowerId = aOwns ? a.comp.flowerId : b.comp.flowerId;
    o.comp.open = aOwns ? a.comp.open : b.comp.open;
    o.prox = unionProximity(a.prox, b.prox);
    return o;
}

// The floret tone of a sample's components (SPEC §5), for its albedo: the disc pattern of the
// densest core at its point; footprint: the pixel's width there (0: point-sampled).
float floretTone(Components c, float footprint) {
    return c.core > 0.0 ? discPattern(c.discPoint, c.discRadius, footprint).tone : 0.0;
}
