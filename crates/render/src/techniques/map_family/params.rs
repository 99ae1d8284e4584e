//! The parameters every member of the shadow-map family has, each of which can be zeroed to
//! show its artifact on purpose (see the module notes of `map_family`).

use crate::params::{ParamKind, ParamSpec};

/// The parameters every member of the family has.
pub const COMMON_PARAMS: [ParamSpec; 7] = [
    ParamSpec {
        name: "map_size",
        kind: ParamKind::Int {
            min: 16,
            max: 16384,
        },
        default: "2048",
        help: "shadow map width and height in texels",
    },
    ParamSpec {
        name: "bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0.02",
        help: "constant depth bias, world units along the light's view axis (0 shows acne; large values peter-panning)",
    },
    ParamSpec {
        name: "slope_bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "1",
        help: "slope-scaled bias in the shader: texels x tan(angle between normal and light)",
    },
    ParamSpec {
        name: "raster_slope_bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0",
        help: "slope-scaled depth bias of the depth pass (pipeline depth-bias state)",
    },
    ParamSpec {
        name: "normal_offset",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0.5",
        help: "move the lookup this many texels along the surface normal (x sin of the angle to the light)",
    },
    ParamSpec {
        name: "cull",
        kind: ParamKind::Choice(&["none", "back", "front"]),
        default: "none",
        help: "faces culled in the depth pass; front stores back faces (fails on single-sided geometry: an open plane, the bunny's holes)",
    },
    ParamSpec {
        name: "debug",
        kind: ParamKind::Choice(&["none", "shadow-map"]),
        default: "none",
        help: "shadow-map: show the first light's depth maps (all faces or cascades) in a corner of the image",
    },
];
