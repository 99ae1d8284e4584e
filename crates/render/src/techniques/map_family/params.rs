//! The parameters every member of the shadow-map family has, each of which can be zeroed to
//! show its artifact on purpose (see the module notes of `map_family`): one declaration,
//! embedded as the `base` of each member's own parameters.

crate::choice! {
    /// Faces culled in the family's depth pass (pipeline state).
    pub enum Cull {
        /// Closed objects (`scene_gpu::closed_outward`) back faces only, open ones both sides.
        Auto = "auto",
        /// Both sides drawn.
        None = "none",
        /// Back faces culled: the map stores front faces.
        Back = "back",
        /// Front faces culled: the map stores back faces.
        Front = "front",
    }
}

impl Cull {
    /// The depth pass's cull mode (`auto`: that of its open objects; its closed ones are
    /// drawn with front faces culled).
    pub fn face(self) -> Option<wgpu::Face> {
        match self {
            Cull::Auto | Cull::None => None,
            Cull::Back => Some(wgpu::Face::Back),
            Cull::Front => Some(wgpu::Face::Front),
        }
    }
}

crate::choice! {
    /// What a light's single frustum is fitted to (`frustum`).
    pub enum Frustum {
        /// The objects that can cast (`light_space::fit_to_caster_boxes`).
        Casters = "casters",
        /// The whole scene's box (`light_space::fit_light_frustum`).
        Scene = "scene",
    }
}

crate::choice! {
    /// Contact shadows (`contact`): a short march toward the light through the G-buffer.
    pub enum Contact {
        /// The map alone.
        Off = "off",
        /// The map's visibility times the contact term.
        On = "on",
        /// The contact term alone (the teaching view: what the march catches).
        Only = "only",
    }
}

crate::param_set! {
    /// What every member of the shadow-map family has: the map's size and the biases.
    /// `bias`, `slope_bias` and `normal_offset` are uniforms (a change writes one); `map_size`
    /// makes the maps again; `cull` and `raster_slope_bias` are the depth pipeline's state.
    pub struct MapParams {
        map_size: u32 = "2048", Int(16, 16384), "shadow map width and height in texels (per cube face, per cascade)";
        bias: f32 = "1", Float(0.0, 100.0), "constant depth bias in texels: this many times the world size of one map texel at the receiver, along the light's view axis (0 shows acne; large values peter-panning)";
        slope_bias: f32 = "0", Float(0.0, 100.0), "slope-scaled bias in the shader: texels x tan(angle between normal and light)";
        raster_slope_bias: f32 = "0", Float(0.0, 100.0), "slope-scaled depth bias of the depth pass (pipeline depth-bias state)";
        normal_offset: f32 = "0.5", Float(0.0, 100.0), "move the lookup this many texels along the surface normal (x sin of the angle to the light)";
        frustum: Frustum = "casters", Choice, "a single map's frustum: fitted to what can cast (the smallest cone around the casters for point and spot lights, their rectangle for a sun) or to the whole scene (what the fit buys); cube faces and cascades have their own";
        contact: Contact = "off", Choice, "contact shadows: march contact_steps samples over contact_length toward the light from each surface point through the G-buffer; a sample behind what the camera sees there, by less than contact_thickness, shadows it (on: times the map's visibility; only: the march alone)";
        contact_steps: u32 = "16", Int(1, 64), "contact shadows: samples along the march (jittered per pixel)";
        contact_length: f32 = "0.02", Float(0.0, 1.0), "contact shadows: the march's length, as a fraction of the point's distance from the camera (so the same on screen at any scene scale)";
        contact_thickness: f32 = "0.03", Float(0.0, 1.0), "contact shadows: how far behind the seen surface a sample still counts as inside it, as a fraction of the sample's distance from the camera";
        cull: Cull = "auto", Choice, "faces culled in the depth pass: auto stores a closed object's back faces (no acne on its lit side, whatever the bias) and both sides of an open one; front stores back faces of everything (fails on single-sided geometry: an open plane, the bunny's holes); none both sides";
    }
}
