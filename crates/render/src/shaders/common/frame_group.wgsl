// The frame's bind group, at its fixed place (`frame::group::FRAME`, bound from
// `FrameBindings::frame`; layout `FrameLayouts::frame`): every pass that reads the view or the
// lights declares them from here, after `view.wgsl`. Binding 2 holds the facet planes
// (`facet.wgsl`, composed as `shaders::facet(0, 2)` where a pass needs them).

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
