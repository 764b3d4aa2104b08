//! `validate`'s warning for a scene whose rays double at every bounce: reading the scene's
//! materials against its render settings (the ray budget itself is `options`' and the tracer's).

use crate::json_reader::{join, Reader};
use crate::options::{worst_pixel_rays, RenderOptions};
use crate::real::max_elem;
use crate::scene::Material;

/// `validate`'s warning for a scene that can grow exponentially: each used material that both
/// reflects and transmits (so each of its hits casts two children) and whose weights do not decay
/// fast enough for `min_contribution` to stop the recursion before a pixel needs more rays than
/// its budget (`pixels`: the scene camera's image size, when it read).
#[allow(clippy::too_many_arguments)]
pub fn warn_growth(
    reader: &mut Reader,
    opts: &RenderOptions,
    materials: &[Material],
    names: &[String],
    used: &[bool],
    lights: usize,
    pixels: Option<u64>,
) {
    let budget = opts.pixel_budget(pixels.unwrap_or(1));
    for (i, m) in materials.iter().enumerate() {
        let (ks, kt) = (max_elem(m.specular), max_elem(m.transmission));
        if !(used.get(i).copied().unwrap_or(false) && ks > 0.0 && kt > 0.0) {
            continue;
        }
        let worst = worst_pixel_rays(opts, ks, kt, lights);
        if worst > budget as f64 {
            reader.warn(
                join("materials", &names[i]),
                format!(
                    "reflects (specular {}) and transmits (transmission {}), and its weights do \
                     not decay below min_contribution ({}) before max_depth ({}): this scene's \
                     rays double at every bounce, up to {:.2e} rays for one pixel; each pixel \
                     stops at its ray budget of {budget} rays (render.max_rays_per_pixel, or its \
                     share of render.max_rays_per_frame) and keeps the colour it has (pruned: \
                     ray_budget)",
                    ks, kt, opts.min_contribution, opts.max_depth, worst
                ),
            );
        }
    }
}
