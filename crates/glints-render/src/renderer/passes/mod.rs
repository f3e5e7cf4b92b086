//! One file per pass of the frame. Each pass is built per frame from the uploaded scene and
//! the targets (`new`: its bind groups) and records itself into the frame's encoder
//! (`record`, with the timer's slot for its timestamps); `Renderer::render` lists them.

pub(crate) mod classify;
pub(crate) mod cull;
pub(crate) mod forward;
pub(crate) mod lighting;
pub(crate) mod tonemap;
pub(crate) mod visibility;
