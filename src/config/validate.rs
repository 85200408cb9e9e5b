//! Range checks on a parsed scenario; every error names the key, the value and what is allowed.

use super::{ConfigError, Derived, Intruder, IntruderStart, Scenario};

/// Largest solids fraction the radius-growth packing reaches reliably.
pub const MAX_SOLIDS_FRACTION: f64 = 0.58;

/// Most output bins of `[coarse_grain]` (the grid is dense: memory and log size).
pub const MAX_CG_BINS: usize = 100_000;

fn finite(key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ConfigError::invalid(key, v, "must be a finite number"))
    }
}

fn positive(key: &str, v: f64) -> Result<f64, ConfigError> {
    if finite(key, v)? > 0.0 {
        Ok(v)
    } else {
        Err(ConfigError::invalid(key, v, "must be > 0"))
    }
}

fn non_negative(key: &str, v: f64) -> Result<f64, ConfigError> {
    if finite(key, v)? >= 0.0 {
        Ok(v)
    } else {
        Err(ConfigError::invalid(key, v, "must be >= 0"))
    }
}

impl Scenario {
    /// Checks every value against its allowed range, table by table, in the
    /// order of the scenario file (the first failing check is reported).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_name()?;
        self.validate_material()?;
        self.validate_contact()?;
        self.validate_geometry()?;
        self.validate_walls()?;
        self.validate_lees_edwards()?;
        self.validate_family_geometry()?;
        self.validate_gravity()?;
        self.validate_packing()?;
        let largest_species_d = self.validate_species()?;
        let largest_d = self.validate_intruders(largest_species_d)?;
        self.validate_periodic_lengths(largest_d)?;
        self.validate_run()?;
        self.validate_coarse_grain()?;
        crate::scenarios::check(self)?;
        self.validate_frame_interval()
    }

    /// `name`: non-empty, letters, digits, `_` or `-` (it names output files).
    fn validate_name(&self) -> Result<(), ConfigError> {
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(ConfigError::invalid(
                "name",
                format!("{:?}", self.name),
                "must be non-empty, letters, digits, '_' or '-'",
            ));
        }
        Ok(())
    }

    /// `[material]`: diameter, density, restitution in (0, 1], friction.
    fn validate_material(&self) -> Result<(), ConfigError> {
        let m = &self.material;
        positive("material.diameter", m.diameter)?;
        positive("material.density", m.density)?;
        if !(finite("material.restitution", m.restitution)? > 0.0 && m.restitution <= 1.0) {
            return Err(ConfigError::invalid(
                "material.restitution",
                m.restitution,
                "must be in (0, 1]",
            ));
        }
        non_negative("material.friction", m.friction)?;
        Ok(())
    }

    /// `[contact]` and `[contact.hertz]`: stiffness (or Hertz constants),
    /// tangential ratio, unloading slope, steps per collision.
    fn validate_contact(&self) -> Result<(), ConfigError> {
        let c = &self.contact;
        match &c.hertz {
            Some(h) => {
                positive("contact.hertz.youngs_modulus", h.youngs_modulus)?;
                positive("contact.hertz.v_max", h.v_max)?;
                if !(finite("contact.hertz.poisson_ratio", h.poisson_ratio)? > -1.0
                    && h.poisson_ratio < 0.5)
                {
                    return Err(ConfigError::invalid(
                        "contact.hertz.poisson_ratio",
                        h.poisson_ratio,
                        "must be in (-1, 0.5)",
                    ));
                }
            }
            None => {
                positive("contact.k1", c.k1)?;
            }
        }
        positive("contact.kt_ratio", c.kt_ratio)?;
        non_negative("contact.unloading_slope", c.unloading_slope)?;
        if finite("contact.steps_per_collision", c.steps_per_collision)? < 5.0 {
            return Err(ConfigError::invalid(
                "contact.steps_per_collision",
                c.steps_per_collision,
                "must be >= 5 (fewer steps per collision make the integration unstable; 30 is the default)",
            ));
        }
        Ok(())
    }

    /// `[geometry]`: cell lengths, skin and the names of the periodic axes.
    fn validate_geometry(&self) -> Result<(), ConfigError> {
        let g = &self.geometry;
        positive("geometry.length_x_d", g.length_x_d)?;
        positive("geometry.gap_y_d", g.gap_y_d)?;
        positive("geometry.depth_z_d", g.depth_z_d)?;
        positive("geometry.skin_d", g.skin_d)?;
        for axis in &g.periodic {
            if !matches!(axis.as_str(), "x" | "y" | "z") {
                return Err(ConfigError::invalid(
                    "geometry.periodic",
                    format!("{axis:?}"),
                    "entries must be \"x\", \"y\" or \"z\"",
                ));
            }
        }
        Ok(())
    }

    /// `[walls]`: wall sphere size and wall velocities.
    fn validate_walls(&self) -> Result<(), ConfigError> {
        let w = &self.walls;
        positive("walls.sphere_diameter_d", w.sphere_diameter_d)?;
        finite("walls.lower_velocity", w.lower_velocity)?;
        finite("walls.upper_velocity", w.upper_velocity)?;
        Ok(())
    }

    /// `lees_edwards`: a positive shear rate, a non-negative initial temperature.
    fn validate_lees_edwards(&self) -> Result<(), ConfigError> {
        if let Some(le) = &self.lees_edwards {
            positive("lees_edwards.shear_rate", le.shear_rate)?;
            non_negative(
                "lees_edwards.initial_temperature_star",
                le.initial_temperature_star,
            )?;
        }
        Ok(())
    }

    /// `gravity`: three finite components.
    fn validate_gravity(&self) -> Result<(), ConfigError> {
        for (k, v) in self.gravity.iter().enumerate() {
            finite(&format!("gravity[{k}]"), *v)?;
        }
        Ok(())
    }

    /// `[packing]`: solids fraction up to [`MAX_SOLIDS_FRACTION`], initial
    /// radius fraction in (0, 1], bed height.
    fn validate_packing(&self) -> Result<(), ConfigError> {
        let p = &self.packing;
        let nu = positive("packing.solids_fraction", p.solids_fraction)?;
        if nu > MAX_SOLIDS_FRACTION {
            return Err(ConfigError::invalid(
                "packing.solids_fraction",
                nu,
                &format!(
                    "must be <= {MAX_SOLIDS_FRACTION} (denser beds cannot be packed by radius growth)"
                ),
            ));
        }
        let f0 = positive("packing.initial_radius_fraction", p.initial_radius_fraction)?;
        if f0 > 1.0 {
            return Err(ConfigError::invalid(
                "packing.initial_radius_fraction",
                f0,
                "must be in (0, 1]",
            ));
        }
        non_negative("packing.bed_height_d", p.bed_height_d)?;
        Ok(())
    }

    /// `[[species]]`: sizes, densities and volume shares adding up to 1.
    /// Returns the largest diameter [d], at least the flow particle's 1.
    fn validate_species(&self) -> Result<f64, ConfigError> {
        let mut share_sum = 0.0;
        let mut largest_d = 1.0_f64;
        for (k, sp) in self.species.iter().enumerate() {
            largest_d = largest_d.max(positive(
                &format!("species[{k}].diameter_d"),
                sp.diameter_d,
            )?);
            share_sum += positive(&format!("species[{k}].volume_share"), sp.volume_share)?;
            if let Some(rho) = sp.density {
                positive(&format!("species[{k}].density"), rho)?;
            }
        }
        if !self.species.is_empty() && (share_sum - 1.0).abs() > 1e-9 {
            return Err(ConfigError::invalid(
                "species[*].volume_share",
                share_sum,
                "the shares must add up to 1",
            ));
        }
        Ok(largest_d)
    }

    /// `[[intruder]]`, each in turn; returns `largest_d` raised to the
    /// largest intruder size ratio.
    fn validate_intruders(&self, largest_d: f64) -> Result<f64, ConfigError> {
        let mut largest_d = largest_d;
        for (k, intruder) in self.intruder.iter().enumerate() {
            largest_d = largest_d.max(self.validate_intruder(k, intruder)?);
        }
        Ok(largest_d)
    }

    /// `intruder[k]`: size ratio, density or mass ratio (not both), start
    /// position; returns the size ratio.
    fn validate_intruder(&self, k: usize, intruder: &Intruder) -> Result<f64, ConfigError> {
        let key = |f: &str| format!("intruder[{k}].{f}");
        let phi = positive(&key("size_ratio"), intruder.size_ratio)?;
        match (intruder.density_ratio, intruder.mass_ratio) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::invalid(
                    &key("mass_ratio"),
                    "set",
                    "give density_ratio or mass_ratio, not both",
                ));
            }
            (Some(r), None) => {
                positive(&key("density_ratio"), r)?;
            }
            (None, Some(r)) => {
                positive(&key("mass_ratio"), r)?;
            }
            (None, None) => {}
        }
        self.validate_family_intruder_fits(k, phi)?;
        if let Some(pos) = intruder.position_d {
            for (a, v) in pos.iter().enumerate() {
                finite(&format!("intruder[{k}].position_d[{a}]"), *v)?;
            }
        }
        self.validate_family_intruder_start(k, intruder)?;
        Ok(phi)
    }

    /// Minimum image needs every periodic length >= 2 x the largest
    /// neighbour cutoff (`largest_d` + `geometry.skin_d`).
    fn validate_periodic_lengths(&self, largest_d: f64) -> Result<(), ConfigError> {
        let g = &self.geometry;
        let cutoff_d = largest_d + g.skin_d;
        for (axis, len) in [("x", g.length_x_d), ("y", g.gap_y_d), ("z", g.depth_z_d)] {
            if g.periodic.iter().any(|a| a == axis) && len < 2.0 * cutoff_d {
                return Err(ConfigError::invalid(
                    &format!(
                        "geometry.{}",
                        match axis {
                            "x" => "length_x_d",
                            "y" => "gap_y_d",
                            _ => "depth_z_d",
                        }
                    ),
                    len,
                    &format!(
                        "a periodic length must be >= 2 x the neighbour cutoff (largest diameter + geometry.skin_d = {cutoff_d} d), i.e. >= {} d",
                        2.0 * cutoff_d
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `[run]`: duration, output intervals, overlap limit, averaging, MSD and zones.
    fn validate_run(&self) -> Result<(), ConfigError> {
        let r = &self.run;
        positive("run.duration", r.duration)?;
        positive("run.frame_interval", r.frame_interval)?;
        non_negative("run.points_interval", r.points_interval)?;
        positive("run.max_overlap_d", r.max_overlap_d)?;
        if let Some(t) = r.average_from.time() {
            non_negative("run.average_from", t)?;
        }
        positive("run.msd_interval", r.msd_interval)?;
        if r.msd_max_lag == 0 {
            return Err(ConfigError::invalid("run.msd_max_lag", 0, "must be >= 1"));
        }
        if r.zones == 0 {
            return Err(ConfigError::invalid("run.zones", 0, "must be >= 1"));
        }
        Ok(())
    }

    /// `[coarse_grain]`: kernel width, bins; on a periodic y the kernel's
    /// support must fit in half the period (one image each side).
    fn validate_coarse_grain(&self) -> Result<(), ConfigError> {
        let Some(cg) = &self.coarse_grain else {
            return Ok(());
        };
        let w = positive("coarse_grain.width_d", cg.width_d)?;
        if !(1..=MAX_CG_BINS).contains(&cg.bins) {
            return Err(ConfigError::invalid(
                "coarse_grain.bins",
                cg.bins,
                &format!("must be in 1..={MAX_CG_BINS}"),
            ));
        }
        let support_d = w * crate::diagnostics::coarse_grain::support_per_width(cg.kernel);
        let gap_d = self.geometry.gap_y_d;
        if self.geometry.periodic.iter().any(|a| a == "y") && support_d > 0.5 * gap_d {
            return Err(ConfigError::invalid(
                "coarse_grain.width_d",
                w,
                &format!(
                    "on a periodic y the {} kernel's support ({support_d} d) must be <= half the period geometry.gap_y_d = {gap_d} d, i.e. width_d <= {} d",
                    cg.kernel.key(),
                    0.5 * gap_d / crate::diagnostics::coarse_grain::support_per_width(cg.kernel)
                ),
            ));
        }
        Ok(())
    }

    /// `run.frame_interval` must be at least the time step `dt = tau / steps_per_collision`.
    fn validate_frame_interval(&self) -> Result<(), ConfigError> {
        let derived = Derived::new(self);
        let r = &self.run;
        if r.frame_interval < derived.dt {
            return Err(ConfigError::invalid(
                "run.frame_interval",
                r.frame_interval,
                &format!(
                    "must be >= the time step dt = {:.3e} s (dt follows from material.diameter, material.density, contact.k1 and contact.steps_per_collision)",
                    derived.dt
                ),
            ));
        }
        Ok(())
    }
}

/// Checks that depend on the scenario family (bumpy walls, floor); each is
/// called at its place in the check order of [`Scenario::validate`].
impl Scenario {
    /// Bumpy walls lie in planes normal to y, the floor is z = 0: those
    /// axes cannot also be periodic.
    fn validate_family_geometry(&self) -> Result<(), ConfigError> {
        let w = &self.walls;
        let periodic_y = self.geometry.periodic.iter().any(|a| a == "y");
        let periodic_z = self.geometry.periodic.iter().any(|a| a == "z");
        if w.bumpy && periodic_y {
            return Err(ConfigError::invalid(
                "walls.bumpy",
                true,
                "bumpy walls lie in planes normal to y; y cannot also be periodic",
            ));
        }
        if w.floor && periodic_z {
            return Err(ConfigError::invalid(
                "walls.floor",
                true,
                "the floor is the plane z = 0; z cannot also be periodic",
            ));
        }
        Ok(())
    }

    /// Between bumpy walls, an intruder of `phi` d must fit in the gap
    /// between the wall spheres: `phi + 2 r_wall < gap`.
    fn validate_family_intruder_fits(&self, k: usize, phi: f64) -> Result<(), ConfigError> {
        let w = &self.walls;
        let gap_d = self.geometry.gap_y_d;
        if w.bumpy {
            let wall_r_d = 0.5 * w.sphere_diameter_d;
            if phi + 2.0 * wall_r_d >= gap_d {
                return Err(ConfigError::invalid(
                    &format!("intruder[{k}].size_ratio"),
                    phi,
                    &format!(
                        "an intruder of {phi} d does not fit in a gap of {gap_d} d between wall spheres of {} d",
                        w.sphere_diameter_d
                    ),
                ));
            }
        }
        Ok(())
    }

    /// An intruder starting on the floor needs `walls.floor = true`.
    fn validate_family_intruder_start(
        &self,
        k: usize,
        intruder: &Intruder,
    ) -> Result<(), ConfigError> {
        if intruder.start == IntruderStart::Floor && !self.walls.floor {
            return Err(ConfigError::invalid(
                &format!("intruder[{k}].start"),
                "\"floor\"",
                "needs walls.floor = true",
            ));
        }
        Ok(())
    }
}
