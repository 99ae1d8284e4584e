//! What can go wrong in the renderer, in two kinds: the GPU's and the user's.

/// Every fallible call of the renderer and of a technique returns this; the message says what
/// failed and, where it can, what to change.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter, device lost, a GPU call failed.
    #[error("{0}")]
    Gpu(String),
    /// A user-supplied value the GPU cannot take (sizes, limits, parameters).
    #[error("{0}")]
    Input(String),
}
