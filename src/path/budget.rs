//! What a band may cost: the most images accepted, and its memory estimated
//! before it is built, so a request that would not fit is refused up front.

use crate::error::{DsmError, Result};

/// Most band images a survey or design accepts (more only add cost: the
/// refinement of the band's top, not its resolution, sets the saddle).
pub const MAX_IMAGES: usize = 1000;

/// Estimated peak memory (bytes) of a band of `images + 1` states of `dim`
/// free DOFs relaxed with Newton-preconditioned images: about a dozen
/// `dim`-vectors per image (images, gradients, tangents, steps, the
/// rollback copy) plus one sparse Hessian and Cholesky factor (about 7 kB
/// per DOF on these meshes) per image evaluated at once (one per core).
/// Factors kept between iterations (`PathOptimizer::Newton { refresh > 1 }`)
/// are not counted: they are optional, and dropped at run time when they
/// would take more than a quarter of the memory (`path::newton_step`).
pub fn band_memory(dim: usize, images: usize) -> f64 {
    let per_image = 12.0 * 8.0 * dim as f64;
    let direct = 7.0e3 * dim as f64;
    (images as f64 + 1.0) * per_image + crate::limits::cores() as f64 * direct
}

/// Checks band options for a scene of `dim` free DOFs before any work:
/// `images` in `2..=MAX_IMAGES` (a band needs an interior image) and
/// within memory, `path_iterations` at least 1.
pub fn check_band(dim: usize, images: usize, path_iterations: usize) -> Result<()> {
    if !(2..=MAX_IMAGES).contains(&images) {
        return Err(DsmError::invalid(format!(
            "images = {images}: a band needs 2 to {MAX_IMAGES} intervals (at least one interior image)"
        )));
    }
    if path_iterations == 0 {
        return Err(DsmError::invalid("path_iterations must be at least 1"));
    }
    crate::limits::check_memory(
        &format!("a band of {} images of {dim} DOFs", images + 1),
        band_memory(dim, images),
    )
}
