// Robot meshes: per-vertex normals and colours, one instance (model matrix, tint) per visual,
// ambient light plus two directional lights. Lighting is two-sided: CAD meshes often mix windings.

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: direction the light travels (world), w: intensity
    light1: vec4<f32>,
    light2: vec4<f32>,
    // x: ambient intensity
    ambient: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) m0: vec4<f32>,
    @location(4) m1: vec4<f32>,
    @location(5) m2: vec4<f32>,
    @location(6) m3: vec4<f32>,
    @location(7) tint: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    var out: VertexOut;
    out.clip = globals.view_proj * (model * vec4<f32>(v.position, 1.0));
    // the model matrix is rigid (mesh scale is baked into the vertices): it rotates normals too
    out.normal = (model * vec4<f32>(v.normal, 0.0)).xyz;
    out.color = v.color * v.tint;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let d1 = abs(dot(n, -globals.light1.xyz)) * globals.light1.w;
    let d2 = abs(dot(n, -globals.light2.xyz)) * globals.light2.w;
    let light = globals.ambient.x + d1 + d2;
    return vec4<f32>(in.color.rgb * light, in.color.a);
}
