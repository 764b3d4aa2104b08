//! Rays cast, counted by kind: what the tracer actually did for a frame. Also the ray budget of the
//! pixel being traced, which every cast takes one ray from.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RayCounts {
    pub primary: u64,
    pub reflected: u64,
    pub transmitted: u64,
    pub shadow: u64,
    /// Pixels that spent their ray budget: each was finished with the rays it had cast, its
    /// remaining rays recorded as pruned `ray_budget`.
    pub budget_pixels: u64,
    /// The current pixel's rays still to cast (`Tracer::pixel` sets it; unlimited outside one).
    #[serde(skip)]
    left: u32,
    /// The current pixel asked for a ray after its budget was spent.
    #[serde(skip)]
    spent: bool,
}

impl Default for RayCounts {
    fn default() -> Self {
        RayCounts {
            primary: 0,
            reflected: 0,
            transmitted: 0,
            shadow: 0,
            budget_pixels: 0,
            left: u32::MAX,
            spent: false,
        }
    }
}

impl RayCounts {
    pub fn total(&self) -> u64 {
        self.primary + self.reflected + self.transmitted + self.shadow
    }

    pub fn add(&mut self, o: &RayCounts) {
        self.primary += o.primary;
        self.reflected += o.reflected;
        self.transmitted += o.transmitted;
        self.shadow += o.shadow;
        self.budget_pixels += o.budget_pixels;
    }

    /// Starts a pixel whose budget is `budget` rays (at least 1), its primary ray already taken.
    #[inline(always)]
    pub fn begin_pixel(&mut self, budget: u32) {
        self.left = budget.saturating_sub(1);
        self.spent = false;
    }

    /// Takes one ray from the pixel's budget: false (and the pixel is counted as having spent
    /// it) when none is left.
    #[inline(always)]
    pub fn take_ray(&mut self) -> bool {
        if self.left > 0 {
            self.left -= 1;
            true
        } else {
            self.spent = true;
            false
        }
    }

    /// Ends the pixel: counts it if it spent its budget; outside a pixel the budget is unlimited.
    #[inline(always)]
    pub fn end_pixel(&mut self) -> bool {
        let spent = self.spent;
        self.budget_pixels += spent as u64;
        self.left = u32::MAX;
        self.spent = false;
        spent
    }
}
