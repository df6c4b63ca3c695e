//! Auto-fit: one scale for every view, so lengths compare across the views.

use glam::DVec2;

/// The screen-space box of one view's points, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds2 {
    /// Lower-left corner `(u_min, v_min)`.
    pub min: DVec2,
    /// Upper-right corner `(u_max, v_max)`.
    pub max: DVec2,
}

/// Smallest extent a view is fitted to (metres), so a single joint or a flat chain still gets
/// a sensible scale instead of a division by zero.
pub const MIN_EXTENT: f64 = 0.1;

impl Bounds2 {
    /// The box around the finite points of `points`, grown to at least [`MIN_EXTENT`] on each
    /// axis about its centre. `None` when no point is finite.
    #[must_use]
    pub fn around(points: impl IntoIterator<Item = DVec2>) -> Option<Self> {
        let mut acc: Option<(DVec2, DVec2)> = None;
        for p in points.into_iter().filter(|p| p.is_finite()) {
            acc = Some(match acc {
                None => (p, p),
                Some((lo, hi)) => (lo.min(p), hi.max(p)),
            });
        }
        let (lo, hi) = acc?;
        let centre = 0.5 * (lo + hi);
        let half = (0.5 * (hi - lo)).max(DVec2::splat(0.5 * MIN_EXTENT));
        Some(Self {
            min: centre - half,
            max: centre + half,
        })
    }

    /// Width and height (metres).
    #[must_use]
    pub fn extent(&self) -> DVec2 {
        self.max - self.min
    }
}

/// The pixels-per-metre scale that fits the largest extent of all `views` into `size` pixels.
#[must_use]
pub fn common_scale(views: &[Bounds2], size: f64) -> f64 {
    let largest = views
        .iter()
        .map(|b| b.extent().max_element())
        .fold(MIN_EXTENT, f64::max);
    size / largest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_degenerate_boxes_and_skips_nan() {
        let b = Bounds2::around([DVec2::new(1.0, 2.0), DVec2::new(f64::NAN, 0.0)]).unwrap();
        assert!((b.extent() - DVec2::splat(MIN_EXTENT)).length() < 1e-12);
        assert!(Bounds2::around([DVec2::new(f64::INFINITY, 0.0)]).is_none());
    }

    #[test]
    fn scale_fits_the_largest_view() {
        let a = Bounds2::around([DVec2::ZERO, DVec2::new(2.0, 1.0)]).unwrap();
        let b = Bounds2::around([DVec2::ZERO, DVec2::new(0.5, 4.0)]).unwrap();
        assert!((common_scale(&[a, b], 400.0) - 100.0).abs() < 1e-12);
    }
}
