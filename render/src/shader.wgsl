// Instanced shapes with a MuJoCo-style headlight (ambient + diffuse, no specular) and the
// procedural wall and floor patterns of appearance.rs.

struct View {
    view_proj: mat4x4<f32>,
    // xyz: unit vector towards the light (the camera's backward direction); w: ambient.
    light: vec4<f32>,
    // x: diffuse intensity; y: 1 when patterns are drawn.
    params: vec4<f32>,
};

struct Look {
    secondary: vec4<f32>,
    // x: pattern code (appearance.rs `Pattern`), y: scale in metres.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> looks: array<Look, 16>;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // Rows of the 3x4 local-to-world matrix (rotation times scale | translation).
    @location(2) row0: vec4<f32>,
    @location(3) row1: vec4<f32>,
    @location(4) row2: vec4<f32>,
    @location(5) color: vec3<f32>,
    // Bits 0-5: hidden cube faces (+x, -x, +y, -y, +z, -z); bits 8-15: look index.
    @location(6) flags: u32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) @interpolate(flat) look: u32,
};

fn face_bit(n: vec3<f32>) -> u32 {
    if n.x > 0.5 { return 1u; }
    if n.x < -0.5 { return 2u; }
    if n.y > 0.5 { return 4u; }
    if n.y < -0.5 { return 8u; }
    if n.z > 0.5 { return 16u; }
    if n.z < -0.5 { return 32u; }
    return 0u;
}

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    let p = vec4<f32>(v.position, 1.0);
    let world = vec3<f32>(dot(v.row0, p), dot(v.row1, p), dot(v.row2, p));
    // Exact for cube faces (axis-aligned normals) and uniformly scaled spheres.
    let n = vec3<f32>(dot(v.row0.xyz, v.normal), dot(v.row1.xyz, v.normal), dot(v.row2.xyz, v.normal));
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    if (v.flags & face_bit(v.normal)) != 0u {
        // A hidden face: all its vertices land in front of the near plane, so the clipper
        // drops its triangles before setup.
        out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
    }
    out.world = world;
    out.normal = normalize(n);
    out.color = v.color;
    out.look = (v.flags >> 8u) & 255u;
    return out;
}

// Fraction of a period covered by a line of relative width `w` at coordinate `t`, fading to
// the mean `w` where the pattern is finer than a pixel (`ft`: screen-space change of `t`), so
// distant patterns blur instead of aliasing (what MuJoCo's mipmapped textures do).
fn line(t: f32, w: f32, ft: f32) -> f32 {
    let sharp = select(0.0, 1.0, fract(t) < w);
    return mix(sharp, w, clamp(ft / w - 0.5, 0.0, 1.0));
}

fn pattern(code: u32, s: f32, world: vec3<f32>, n: vec3<f32>, fw: vec3<f32>) -> f32 {
    let on_top = abs(n.z) > 0.5;
    // Wall face coordinates: u along the face, v up.
    let across_x = abs(n.x) > 0.5;
    let u = select(world.x, world.y, across_x);
    let fu = select(fw.x, fw.y, across_x);
    let v = world.z;
    let fv = fw.z;
    switch code {
        case 1u: {
            // Bricks: rows of height s, bricks 2s long, every other row shifted by half.
            if on_top { return 0.0; }
            let row = floor(v / s);
            let shift = select(0.0, 0.5, fract(row * 0.5) > 0.25);
            let mortar_v = line(v / s, 0.1, fv / s);
            let mortar_u = line(u / (2.0 * s) + shift, 0.05, fu / (2.0 * s));
            return max(mortar_v, mortar_u);
        }
        case 2u: {
            if on_top { return 0.0; }
            return line(v / s, 0.5, fv / s);
        }
        case 3u: {
            if on_top { return 0.0; }
            return line(u / s, 0.08, fu / s);
        }
        case 4u: {
            let c = floor(world.x / s) + floor(world.y / s);
            let sharp = select(0.0, 1.0, fract(c * 0.5) > 0.25);
            return mix(sharp, 0.5, clamp(max(fw.x, fw.y) / s - 0.5, 0.0, 1.0));
        }
        case 5u: {
            return line(world.y / s, 0.08, fw.y / s);
        }
        case 6u: {
            return max(line(world.x / s, 0.05, fw.x / s), line(world.y / s, 0.05, fw.y / s));
        }
        default: {
            return 0.0;
        }
    }
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    // Derivatives first, in uniform control flow.
    let fw = fwidth(in.world);
    let n = normalize(in.normal);
    var base = in.color;
    if in.look != 0u && view.params.y > 0.5 {
        let look = looks[in.look];
        let m = pattern(u32(look.params.x), look.params.y, in.world, n, fw);
        base = mix(base, look.secondary.xyz, m);
    }
    let lambert = max(dot(n, view.light.xyz), 0.0);
    let shade = view.light.w + view.params.x * lambert;
    return vec4<f32>(clamp(base * shade, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
