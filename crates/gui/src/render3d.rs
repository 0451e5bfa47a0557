//! The 3D view's OpenGL renderer, run inside egui's glow painter through a paint callback.
//!
//! Lit triangle meshes with a depth test (so the arm occludes itself and the wall correctly),
//! unlit lines for the grid, and translucent meshes drawn last without depth writes. Meshes
//! are uploaded on first use and dropped when no frame has used them for a while.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use eframe::egui;
use eframe::egui_glow;
use eframe::glow::{self, HasContext as _};
use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::mesh::{SharedMesh, Topology};

/// One mesh drawn once: its world placement (may include scale) and its colour.
#[derive(Clone)]
pub struct DrawItem {
    pub mesh: SharedMesh,
    pub model: Matrix4<f32>,
    /// RGBA in 0..1; alpha < 1 only takes effect for translucent items (closed shapes,
    /// counter-clockwise seen from outside: their back faces are culled).
    pub color: [f32; 4],
}

/// Everything one frame of the 3D view draws.
#[derive(Clone, Default)]
pub struct SceneFrame {
    pub view_projection: Matrix4<f32>,
    pub eye: Vector3<f32>,
    pub background: [f32; 4],
    pub opaque: Vec<DrawItem>,
    pub lines: Vec<DrawItem>,
    pub translucent: Vec<DrawItem>,
}

struct GpuMesh {
    vao: glow::VertexArray,
    vertices: glow::Buffer,
    indices: glow::Buffer,
    count: i32,
    mode: u32,
    last_used: u64,
}

struct Program {
    program: glow::Program,
    u_mvp: Option<glow::UniformLocation>,
    u_model: Option<glow::UniformLocation>,
    u_normal: Option<glow::UniformLocation>,
    u_color: Option<glow::UniformLocation>,
    u_eye: Option<glow::UniformLocation>,
    u_lit: Option<glow::UniformLocation>,
}

/// GL resources of the 3D view. Create with [`Renderer3d::new`] from the app's creation
/// context; share as `Arc<Mutex<_>>` with the paint callbacks.
pub struct Renderer3d {
    program: Program,
    meshes: HashMap<u64, GpuMesh>,
    frame_counter: u64,
}

// Lighting per vertex (Gouraud), not per fragment: under Mesa's llvmpipe the 3D view is
// bound by fragment work (its cost scales with the view's pixels), and a fragment shader
// that only passes a colour on roughly halves it. The shapes are smooth-shaded cylinders,
// spheres and STL meshes of a few thousand triangles, where the difference hardly shows.
const VERTEX_SHADER: &str = r#"
IN vec3 a_pos;
IN vec3 a_normal;
uniform mat4 u_mvp;
uniform mat4 u_model;
uniform mat3 u_normal;
uniform vec4 u_color;
uniform vec3 u_eye;
uniform float u_lit;
OUT vec4 v_colour;
void main() {
    vec3 world = (u_model * vec4(a_pos, 1.0)).xyz;
    vec4 colour = u_color;
    if (u_lit > 0.5) {
        vec3 n = normalize(u_normal * a_normal);
        vec3 v = normalize(u_eye - world);
        if (dot(n, v) < 0.0) { n = -n; }
        vec3 key = normalize(vec3(0.35, 0.45, 1.0));
        float diffuse = 0.60 * max(dot(n, key), 0.0) + 0.35 * max(dot(n, v), 0.0);
        float specular = 0.25 * pow(max(dot(reflect(-key, n), v), 0.0), 24.0);
        colour = vec4(u_color.rgb * (0.22 + diffuse) + vec3(specular), u_color.a);
    }
    v_colour = colour;
    gl_Position = u_mvp * vec4(a_pos, 1.0);
}
"#;

const FRAGMENT_SHADER: &str = r#"
FIN vec4 v_colour;
void main() {
    FRAG_OUT = v_colour;
}
"#;

impl Renderer3d {
    /// Compiles the shaders. Fails with a message on a GL without GLSL 1.40 / ES 3.00.
    pub fn new(gl: &glow::Context) -> Result<Self, String> {
        let version = egui_glow::ShaderVersion::get(gl);
        if !version.is_new_shader_interface() {
            return Err(format!(
                "the 3D view needs OpenGL 3.1 or OpenGL ES 3.0 (this GL offers {version:?})"
            ));
        }
        let (vs_prefix, fs_prefix) = if version.is_embedded() {
            (
                "#define IN in\n#define OUT out\nprecision highp float;\n",
                "#define FIN in\nprecision mediump float;\nout vec4 frag_out;\n#define FRAG_OUT frag_out\n",
            )
        } else {
            (
                "#define IN in\n#define OUT out\n",
                "#define FIN in\nout vec4 frag_out;\n#define FRAG_OUT frag_out\n",
            )
        };
        let decl = version.version_declaration();
        let vs = format!("{decl}{vs_prefix}{VERTEX_SHADER}");
        let fs = format!("{decl}{fs_prefix}{FRAGMENT_SHADER}");
        // SAFETY: plain GL object creation on the context egui gave us, on its thread.
        let program = unsafe { link_program(gl, &vs, &fs)? };
        Ok(Self {
            program,
            meshes: HashMap::new(),
            frame_counter: 0,
        })
    }

    /// Number of meshes currently uploaded.
    pub fn uploaded_meshes(&self) -> usize {
        self.meshes.len()
    }

    /// Draws `scene` into the callback's viewport (already set by egui's painter).
    pub fn paint(
        &mut self,
        gl: &glow::Context,
        info: &egui::PaintCallbackInfo,
        scene: &SceneFrame,
    ) {
        self.frame_counter += 1;
        let frame = self.frame_counter;
        // SAFETY: all calls below run on egui's GL thread inside its paint callback, with
        // buffers we created and sizes we computed from the same slices.
        unsafe {
            // Only the view's own rectangle: the clip rectangle is the whole panel's, and
            // clearing it would wipe what egui drew beside the view (a banner, say).
            let own = info.viewport.intersect(info.clip_rect);
            let clip = eframe::epaint::ViewportInPixels::from_points(
                &own,
                info.pixels_per_point,
                info.screen_size_px,
            );
            gl.enable(glow::SCISSOR_TEST);
            gl.scissor(
                clip.left_px,
                clip.from_bottom_px,
                clip.width_px,
                clip.height_px,
            );
            let bg = scene.background;
            gl.clear_color(bg[0], bg[1], bg[2], bg[3]);
            gl.clear_depth_f32(1.0);
            gl.depth_mask(true);
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
            gl.enable(glow::DEPTH_TEST);
            gl.depth_func(glow::LEQUAL);
            gl.disable(glow::CULL_FACE);
            gl.disable(glow::BLEND);
            gl.use_program(Some(self.program.program));
            gl.uniform_3_f32(
                self.program.u_eye.as_ref(),
                scene.eye.x,
                scene.eye.y,
                scene.eye.z,
            );

            gl.uniform_1_f32(self.program.u_lit.as_ref(), 1.0);
            for item in &scene.opaque {
                self.draw(gl, item, scene, frame, 1.0);
            }
            gl.uniform_1_f32(self.program.u_lit.as_ref(), 0.0);
            for item in &scene.lines {
                self.draw(gl, item, scene, frame, item.color[3]);
            }
            gl.enable(glow::BLEND);
            // Colour blends; the framebuffer's alpha stays opaque (screenshots, compositors).
            gl.blend_func_separate(
                glow::SRC_ALPHA,
                glow::ONE_MINUS_SRC_ALPHA,
                glow::ZERO,
                glow::ONE,
            );
            gl.depth_mask(false);
            // Translucent surfaces a hair behind their depth: where one coincides with an
            // opaque one (the ghost of a link turned about its own axis of symmetry covers
            // the link's own surface) the opaque one wins instead of striping with it.
            gl.enable(glow::POLYGON_OFFSET_FILL);
            gl.polygon_offset(1.0, 4.0);
            // Closed translucent shapes: only the faces towards the eye (half the blending).
            gl.enable(glow::CULL_FACE);
            gl.cull_face(glow::BACK);
            gl.front_face(glow::CCW);
            gl.uniform_1_f32(self.program.u_lit.as_ref(), 1.0);
            for item in &scene.translucent {
                self.draw(gl, item, scene, frame, item.color[3]);
            }
            gl.disable(glow::CULL_FACE);
            gl.disable(glow::POLYGON_OFFSET_FILL);
            gl.depth_mask(true);
            gl.disable(glow::DEPTH_TEST);
            gl.bind_vertex_array(None);
            gl.use_program(None);
        }
        self.evict(gl, frame);
    }

    unsafe fn draw(
        &mut self,
        gl: &glow::Context,
        item: &DrawItem,
        scene: &SceneFrame,
        frame: u64,
        alpha: f32,
    ) {
        let gpu = match self.meshes.entry(item.mesh.id) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => match unsafe { upload(gl, &item.mesh) }
            {
                Some(gpu) => e.insert(gpu),
                None => return,
            },
        };
        gpu.last_used = frame;
        let mvp = scene.view_projection * item.model;
        let normal = normal_matrix(&item.model);
        let p = &self.program;
        unsafe {
            gl.uniform_matrix_4_f32_slice(p.u_mvp.as_ref(), false, mvp.as_slice());
            gl.uniform_matrix_4_f32_slice(p.u_model.as_ref(), false, item.model.as_slice());
            gl.uniform_matrix_3_f32_slice(p.u_normal.as_ref(), false, normal.as_slice());
            let c = item.color;
            gl.uniform_4_f32(p.u_color.as_ref(), c[0], c[1], c[2], alpha);
            gl.bind_vertex_array(Some(gpu.vao));
            gl.draw_elements(gpu.mode, gpu.count, glow::UNSIGNED_INT, 0);
        }
    }

    fn evict(&mut self, gl: &glow::Context, frame: u64) {
        const KEEP_FRAMES: u64 = 240;
        let stale: Vec<u64> = self
            .meshes
            .iter()
            .filter(|(_, m)| frame.saturating_sub(m.last_used) > KEEP_FRAMES)
            .map(|(&id, _)| id)
            .collect();
        for id in stale {
            if let Some(m) = self.meshes.remove(&id) {
                // SAFETY: objects created by `upload` on this context; no longer referenced.
                unsafe { delete_mesh(gl, m) };
            }
        }
    }

    /// Frees every GL object (call from `App::on_exit`).
    pub fn destroy(&mut self, gl: &glow::Context) {
        for (_, m) in self.meshes.drain() {
            // SAFETY: objects created by `upload` on this context.
            unsafe { delete_mesh(gl, m) };
        }
        // SAFETY: the program was created on this context.
        unsafe { gl.delete_program(self.program.program) };
    }
}

/// A paint callback that draws `scene` with the shared renderer.
pub fn paint_callback(
    rect: egui::Rect,
    renderer: Arc<Mutex<Renderer3d>>,
    scene: Arc<SceneFrame>,
) -> egui::PaintCallback {
    egui::PaintCallback {
        rect,
        callback: Arc::new(egui_glow::CallbackFn::new(move |info, painter| {
            if let Ok(mut r) = renderer.lock() {
                r.paint(painter.gl(), &info, &scene);
            }
        })),
    }
}

fn normal_matrix(model: &Matrix4<f32>) -> Matrix3<f32> {
    let linear: Matrix3<f32> = model.fixed_view::<3, 3>(0, 0).into_owned();
    linear
        .try_inverse()
        .map(|inv| inv.transpose())
        .unwrap_or_else(Matrix3::identity)
}

unsafe fn link_program(gl: &glow::Context, vs: &str, fs: &str) -> Result<Program, String> {
    unsafe {
        let program = gl.create_program()?;
        let mut shaders = Vec::new();
        for (kind, source) in [(glow::VERTEX_SHADER, vs), (glow::FRAGMENT_SHADER, fs)] {
            let shader = gl.create_shader(kind)?;
            gl.shader_source(shader, source);
            gl.compile_shader(shader);
            if !gl.get_shader_compile_status(shader) {
                let log = gl.get_shader_info_log(shader);
                gl.delete_shader(shader);
                gl.delete_program(program);
                return Err(format!("3D view shader failed to compile: {log}"));
            }
            gl.attach_shader(program, shader);
            shaders.push(shader);
        }
        gl.bind_attrib_location(program, 0, "a_pos");
        gl.bind_attrib_location(program, 1, "a_normal");
        gl.link_program(program);
        for shader in shaders {
            gl.detach_shader(program, shader);
            gl.delete_shader(shader);
        }
        if !gl.get_program_link_status(program) {
            let log = gl.get_program_info_log(program);
            gl.delete_program(program);
            return Err(format!("3D view shader failed to link: {log}"));
        }
        let loc = |name: &str| gl.get_uniform_location(program, name);
        Ok(Program {
            program,
            u_mvp: loc("u_mvp"),
            u_model: loc("u_model"),
            u_normal: loc("u_normal"),
            u_color: loc("u_color"),
            u_eye: loc("u_eye"),
            u_lit: loc("u_lit"),
        })
    }
}

unsafe fn upload(gl: &glow::Context, mesh: &crate::mesh::CpuMesh) -> Option<GpuMesh> {
    if mesh.indices.is_empty() {
        return None;
    }
    let mut bytes = Vec::with_capacity(mesh.positions.len() * 24);
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        for v in p.iter().chain(n.iter()) {
            bytes.extend_from_slice(&v.to_ne_bytes());
        }
    }
    let mut index_bytes = Vec::with_capacity(mesh.indices.len() * 4);
    for i in &mesh.indices {
        index_bytes.extend_from_slice(&i.to_ne_bytes());
    }
    unsafe {
        let vao = gl.create_vertex_array().ok()?;
        let vertices = gl.create_buffer().ok()?;
        let indices = gl.create_buffer().ok()?;
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(vertices));
        gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, &bytes, glow::STATIC_DRAW);
        gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(indices));
        gl.buffer_data_u8_slice(glow::ELEMENT_ARRAY_BUFFER, &index_bytes, glow::STATIC_DRAW);
        gl.enable_vertex_attrib_array(0);
        gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, 24, 0);
        gl.enable_vertex_attrib_array(1);
        gl.vertex_attrib_pointer_f32(1, 3, glow::FLOAT, false, 24, 12);
        gl.bind_vertex_array(None);
        gl.bind_buffer(glow::ARRAY_BUFFER, None);
        Some(GpuMesh {
            vao,
            vertices,
            indices,
            count: mesh.indices.len() as i32,
            mode: match mesh.topology {
                Topology::Triangles => glow::TRIANGLES,
                Topology::Lines => glow::LINES,
            },
            last_used: 0,
        })
    }
}

unsafe fn delete_mesh(gl: &glow::Context, m: GpuMesh) {
    unsafe {
        gl.delete_vertex_array(m.vao);
        gl.delete_buffer(m.vertices);
        gl.delete_buffer(m.indices);
    }
}
