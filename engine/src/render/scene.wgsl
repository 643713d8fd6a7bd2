// Ossos scene shader: GPU skinning from a per-joint matrix palette in a
// float texture (no storage buffers, which WebGL2 lacks), one directional
// light with a shadow map, ambient light, per-part colours; a tiled ground;
// overlay lines.

struct Globals {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    // xyz: direction the light travels (unit); w: ambient.
    light_dir: vec4<f32>,
    eye: vec4<f32>,
    // xyz: the ground ring's centre (the player's feet); w: 1 shown, 0 not.
    marker: vec4<f32>,
};

// One drawn character: where its palette starts, which parts show (read per
// instance from the second vertex buffer, `@location(6)`).
struct Instance {
    palette_base: u32,
    mask_lo: u32,
    mask_hi: u32,
    // Bit 0 the player's rim, 1 faded, 2 a block's flash (else a hit's); bits 8-15
    // how much flash is left, of 255.
    flags: u32,
};

@group(0) @binding(0) var<uniform> g: Globals;
// A joint's affine transform: the top three rows of its matrix (the fourth
// is 0, 0, 0, 1).
struct Joint {
    x: vec4<f32>,
    y: vec4<f32>,
    z: vec4<f32>,
};

// Joint i's rows are the three texels from (3 (i mod PALETTE_ROW), i div
// PALETTE_ROW) (render/palette.rs).
@group(0) @binding(1) var palette: texture_2d<f32>;
const PALETTE_ROW: u32 = 512u;
@group(1) @binding(0) var shadow_map: texture_depth_2d;
@group(1) @binding(1) var shadow_sampler: sampler_comparison;
// The same comparison unfiltered: one texel (GL's GLSL allows one sampler
// per texture in an entry point, so no entry point uses both).
@group(1) @binding(2) var shadow_nearest: sampler_comparison;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) joints: vec4<u32>,
    @location(4) weights: vec4<f32>,
    @location(5) part: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    // A part's colour is its material's: the same at its three corners.
    @location(1) @interpolate(flat) color: vec3<f32>,
    @location(2) @interpolate(flat) flags: u32,
    // Where the point, lifted 2 cm along its normal, falls in the shadow
    // map (`shadow_coord`: affine, so interpolating it is exact).
    @location(3) shadow: vec3<f32>,
    // From the point to the eye (for the player's rim).
    @location(4) view: vec3<f32>,
};

// The palette's joint `i`.
fn joint(i: u32) -> Joint {
    let at = vec2<u32>(i % PALETTE_ROW * 3u, i / PALETTE_ROW);
    return Joint(
        textureLoad(palette, at, 0),
        textureLoad(palette, at + vec2<u32>(1u, 0u), 0),
        textureLoad(palette, at + vec2<u32>(2u, 0u), 0),
    );
}

// The record as the vertex shaders take it.
fn instance(record: vec4<u32>) -> Instance {
    return Instance(record.x, record.y, record.z, record.w);
}

fn visible(inst: Instance, part: u32) -> bool {
    if part < 32u {
        return ((inst.mask_lo >> part) & 1u) == 1u;
    }
    return ((inst.mask_hi >> (part - 32u)) & 1u) == 1u;
}

// `m` + `j` weighted by `w`.
fn add_joint(m: Joint, j: Joint, w: f32) -> Joint {
    return Joint(m.x + j.x * w, m.y + j.y * w, m.z + j.z * w);
}

// A rigid part's transform: its one joint's (of weight 1; exactly what
// `skin_matrix` gives it, with one palette entry read instead of four).
fn rigid_matrix(inst: Instance, v: VertexIn) -> Joint {
    return joint(inst.palette_base + v.joints.x);
}

// Linear blend of up to four joints' transforms (a soft skin's vertex).
fn skin_matrix(inst: Instance, v: VertexIn) -> Joint {
    let b = inst.palette_base;
    let first = joint(b + v.joints.x);
    var m = Joint(first.x * v.weights.x, first.y * v.weights.x, first.z * v.weights.x);
    if v.weights.y > 0.0 {
        m = add_joint(m, joint(b + v.joints.y), v.weights.y);
    }
    if v.weights.z > 0.0 {
        m = add_joint(m, joint(b + v.joints.z), v.weights.z);
    }
    if v.weights.w > 0.0 {
        m = add_joint(m, joint(b + v.joints.w), v.weights.w);
    }
    return m;
}

// `m` applied to `p` (w = 1 for a point, 0 for a direction).
fn apply(m: Joint, p: vec4<f32>) -> vec3<f32> {
    return vec3<f32>(dot(m.x, p), dot(m.y, p), dot(m.z, p));
}

// The bodies come in two vertex shaders: the rigid parts' (`vs_body_rigid`,
// `vs_body_shadow_rigid`: one joint a vertex) and the soft skins' (`vs_body`,
// `vs_body_shadow`: up to four), drawn from separate ranges of a body's
// triangles; a software rasteriser runs every branch of `skin_matrix`, so
// the rigid parts would read four palette entries a vertex.

// Where a vertex of a part the instance does not show goes: outside the
// clip volume, so that its triangles are dropped.
const HIDDEN_CLIP = vec4<f32>(0.0, 0.0, -2.0, 1.0);

// Such a vertex in the main pass.
fn hidden() -> VertexOut {
    var out: VertexOut;
    out.clip = HIDDEN_CLIP;
    out.normal = vec3<f32>(0.0, 1.0, 0.0);
    out.color = vec3<f32>(0.0);
    out.flags = 0u;
    out.shadow = vec3<f32>(0.0);
    out.view = vec3<f32>(0.0, 1.0, 0.0);
    return out;
}

@vertex
fn vs_body(v: VertexIn, @location(6) record: vec4<u32>) -> VertexOut {
    let inst = instance(record);
    if !visible(inst, v.part) {
        return hidden();
    }
    return body_vertex(inst, v, skin_matrix(inst, v));
}

@vertex
fn vs_body_rigid(v: VertexIn, @location(6) record: vec4<u32>) -> VertexOut {
    let inst = instance(record);
    if !visible(inst, v.part) {
        return hidden();
    }
    return body_vertex(inst, v, rigid_matrix(inst, v));
}

// The vertex `v` of `inst` posed by `m`.
fn body_vertex(inst: Instance, v: VertexIn, m: Joint) -> VertexOut {
    var out: VertexOut;
    let world = apply(m, vec4<f32>(v.position, 1.0));
    out.clip = g.view_proj * vec4<f32>(world, 1.0);
    out.normal = normalize(apply(m, vec4<f32>(v.normal, 0.0)));
    out.shadow = shadow_coord(world + out.normal * 0.02);
    var color = v.color;
    let flash = f32((inst.flags >> 8u) & 255u) / 255.0;
    if flash > 0.0 {
        let hue = select(vec3<f32>(1.0, 0.12, 0.08), vec3<f32>(0.92, 0.96, 1.0), (inst.flags & 4u) == 4u);
        color = mix(color, hue, 0.75 * flash);
    }
    out.color = color;
    out.flags = inst.flags;
    out.view = g.eye.xyz - world;
    return out;
}

@vertex
fn vs_body_shadow(v: VertexIn, @location(6) record: vec4<u32>) -> @builtin(position) vec4<f32> {
    let inst = instance(record);
    if !visible(inst, v.part) {
        return HIDDEN_CLIP;
    }
    return light_clip(skin_matrix(inst, v), v.position);
}

@vertex
fn vs_body_shadow_rigid(v: VertexIn, @location(6) record: vec4<u32>) -> @builtin(position) vec4<f32> {
    let inst = instance(record);
    if !visible(inst, v.part) {
        return HIDDEN_CLIP;
    }
    return light_clip(rigid_matrix(inst, v), v.position);
}

// `position` posed by `m`, seen from the light.
fn light_clip(m: Joint, position: vec3<f32>) -> vec4<f32> {
    return g.light_view_proj * vec4<f32>(apply(m, vec4<f32>(position, 1.0)), 1.0);
}

// Where `world` falls in the shadow map (an orthographic light): its uv and
// its depth seen from the light.
fn shadow_coord(world: vec3<f32>) -> vec3<f32> {
    let p = g.light_view_proj * vec4<f32>(world, 1.0);
    return vec3<f32>(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5, p.z);
}

// Whether a filtered lookup at `c` falls off the map (lit, then).
fn off_map(c: vec3<f32>) -> bool {
    return c.x < 0.0 || c.x > 1.0 || c.y < 0.0 || c.y > 1.0 || c.z > 1.0;
}

// 0 (in shadow) to 1 (lit) at `c` (a `shadow_coord`; the vertex shaders
// give it, so no pixel pays for the light's matrix): one comparison tap,
// which the linear comparison sampler filters over 2x2 texels
// (percentage-closer filtering).
fn lit(c: vec3<f32>) -> f32 {
    if off_map(c) {
        return 1.0;
    }
    return textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy, c.z - 0.002);
}

// Near the eye: four filtered taps 0.75 texel apart (a 3x3 tent), so a
// shadow's edge has no stair steps where a texel spans several pixels.
fn lit_soft(c: vec3<f32>) -> f32 {
    if off_map(c) {
        return 1.0;
    }
    let texel = 0.75 / vec2<f32>(textureDimensions(shadow_map));
    var sum = 0.0;
    for (var k = 0u; k < 4u; k = k + 1u) {
        let o = vec2<f32>(select(-1.0, 1.0, (k & 1u) == 1u), select(-1.0, 1.0, (k & 2u) == 2u));
        sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, c.xy + o * texel, c.z - 0.002);
    }
    return sum * 0.25;
}

// The ground's cheaper test: one texel compared, no filtering (on a
// software rasteriser the filtered comparison of every ground pixel costs
// about a third of the frame). The texel's centre through the nearest
// comparison sampler, not `textureLoad`, which GL cannot do on a depth
// texture.
fn lit_nearest(c: vec3<f32>) -> f32 {
    if c.x < 0.0 || c.x >= 1.0 || c.y < 0.0 || c.y >= 1.0 || c.z > 1.0 {
        return 1.0;
    }
    let size = vec2<f32>(textureDimensions(shadow_map));
    let uv = (floor(c.xy * size) + 0.5) / size;
    return textureSampleCompareLevel(shadow_map, shadow_nearest, uv, c.z - 0.002);
}

// Diffuse light (scaled by `light`, 0 in shadow), ambient, and a little
// sky light from above.
fn shade_lit(color: vec3<f32>, normal: vec3<f32>, light: f32) -> vec3<f32> {
    let to_light = -g.light_dir.xyz;
    let diffuse = max(dot(normal, to_light), 0.0) * light;
    let ambient = g.light_dir.w;
    let sky = 0.12 * (normal.y * 0.5 + 0.5);
    return color * (ambient + sky + 0.85 * diffuse);
}

@fragment
fn fs_body(in: VertexOut) -> @location(0) vec4<f32> {
    // Faded: every other pixel, in a checkerboard, shows what is behind.
    if (in.flags & 2u) == 2u && ((u32(in.clip.x) + u32(in.clip.y)) & 1u) == 0u {
        discard;
    }
    let normal = normalize(in.normal);
    var shaded = shade_lit(in.color, normal, lit(in.shadow));
    // The player: a gold rim where its surface turns away from the eye,
    // whatever it wears (its colours stay its armour's).
    if (in.flags & 1u) == 1u {
        let facing = clamp(dot(normal, normalize(in.view)), 0.0, 1.0);
        let rim = pow(1.0 - facing, 2.0);
        shaded = mix(shaded, vec3<f32>(1.0, 0.8, 0.25), 0.85 * rim);
    }
    return vec4<f32>(shaded, 1.0);
}

// The ground: a large square at y = 0, tiles of 1 m with darker 5 m lines.
struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    // The point's x and z (the ground is at y = 0).
    @location(0) at: vec2<f32>,
    // `shadow_coord` of the point `lift` above it (see `ground_corner`).
    @location(1) shadow: vec3<f32>,
};

// Corner `i` of two triangles making the square [-1, 1]².
fn square_corner(i: u32) -> vec2<f32> {
    let corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    return corners[i];
}

// Corner `i` of the ground's square of half side `half` about `centre`,
// with its shadow lookup `lift` above the ground.
fn ground_corner(i: u32, centre: vec2<f32>, half: f32, lift: f32) -> GroundOut {
    let c = centre + square_corner(i) * half;
    var out: GroundOut;
    out.at = c;
    out.clip = g.view_proj * vec4<f32>(c.x, 0.0, c.y, 1.0);
    out.shadow = shadow_coord(vec3<f32>(c.x, lift, c.y));
    return out;
}

@vertex
fn vs_ground(@builtin(vertex_index) i: u32) -> GroundOut {
    return ground_corner(i, vec2<f32>(0.0), 60.0, 0.0);
}

// The ground near the eye (a square of 7 m about the point under it),
// drawn first: the whole ground drawn after at the same depth fails the
// depth test there, so only these pixels pay for the filtered shadow.
@vertex
fn vs_ground_near(@builtin(vertex_index) i: u32) -> GroundOut {
    return ground_corner(i, g.eye.xz, 7.0, 0.02);
}

// The ground's colour before light: tiles of 1 m, darker 5 m lines.
fn ground_color(at: vec2<f32>) -> vec3<f32> {
    let tile = floor(at);
    let checker = (i32(tile.x) + i32(tile.y)) & 1;
    var color = select(vec3<f32>(0.36, 0.40, 0.33), vec3<f32>(0.42, 0.46, 0.38), checker == 1);
    let f = abs(fract(at / 5.0 + 0.5) - 0.5) * 5.0;
    if min(f.x, f.y) < 0.03 {
        color = color * 0.7;
    }
    return color;
}

// Fades `shaded` ground into the sky colour far away.
fn fogged(shaded: vec3<f32>, at: vec2<f32>) -> vec4<f32> {
    let d = length(at - g.eye.xz);
    let fog = clamp((d - 25.0) / 35.0, 0.0, 1.0);
    return vec4<f32>(mix(shaded, vec3<f32>(0.52, 0.68, 0.86), fog), 1.0);
}

// Near the eye: the filtered shadow (no stair steps where a texel spans
// several pixels).
@fragment
fn fs_ground_near(in: GroundOut) -> @location(0) vec4<f32> {
    let up = vec3<f32>(0.0, 1.0, 0.0);
    return fogged(shade_lit(ground_color(in.at), up, lit_soft(in.shadow)), in.at);
}

// Elsewhere one texel fetched is enough (a texel is under two pixels).
@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    let up = vec3<f32>(0.0, 1.0, 0.0);
    return fogged(shade_lit(ground_color(in.at), up, lit_nearest(in.shadow)), in.at);
}

// The ring around the player's feet: a square of 1.4 m on the ground about
// the marker, drawn over the ground, blended, a gold band 0.55 to 0.68 m
// from its centre (only these pixels pay for it).
struct RingOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) at: vec2<f32>,
};

@vertex
fn vs_ring(@builtin(vertex_index) i: u32) -> RingOut {
    let c = square_corner(i) * 0.7;
    var out: RingOut;
    out.at = c;
    out.clip = g.view_proj * vec4<f32>(g.marker.x + c.x, g.marker.y + 0.004, g.marker.z + c.y, 1.0);
    return out;
}

@fragment
fn fs_ring(in: RingOut) -> @location(0) vec4<f32> {
    let d = length(in.at);
    let band = smoothstep(0.5, 0.56, d) * (1.0 - smoothstep(0.64, 0.7, d));
    return vec4<f32>(1.0, 0.8, 0.25, 0.8 * band);
}

// Overlay lines: bones and joint crosses, drawn over everything.
struct LineIn {
    @location(0) position: vec3<f32>,
    @location(1) color: vec3<f32>,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
};

@vertex
fn vs_line(v: LineIn) -> LineOut {
    var out: LineOut;
    out.clip = g.view_proj * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}

// Backings: translucent rectangles behind the text, given in clip space.
struct PanelIn {
    @location(0) position: vec2<f32>,
    @location(1) color: vec4<f32>,
};

struct PanelOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_panel(v: PanelIn) -> PanelOut {
    var out: PanelOut;
    out.clip = vec4<f32>(v.position, 0.0, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_panel(in: PanelOut) -> @location(0) vec4<f32> {
    return in.color;
}
