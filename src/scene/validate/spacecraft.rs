//! `[defaults]`, `[[spacecraft]]` and `[random_spacecraft]`: the formation's spacecraft, listed
//! ones first, then the drawn ones.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

use super::checks::Validator;
use crate::limits::{
    BURN_RATE, COORDINATE_M, FUEL_KG, GAMMA_S_PER_M, MASS_KG, SPACECRAFT, Span, THRUST_N,
};
use crate::scene::error::SceneError;
use crate::scene::raw::{RawRandomSpacecraft, RawSpacecraftFields};
use crate::sim::model::Spacecraft;

/// Why one table cannot give both masses.
const MASS_AND_DRY_MASS: &str = "is given with mass; give mass (constant) or dry_mass (the mass is dry_mass + fuel and falls as fuel burns), not both";

/// At most this many spacecraft in a scene ([`SPACECRAFT`]).
pub const MAX_SPACECRAFT: usize = SPACECRAFT.max as usize;

impl Validator<'_> {
    /// `[defaults]`: the values a `[[spacecraft]]` may leave out, each checked as in a spacecraft;
    /// a name or position is never a default.
    pub(crate) fn defaults(
        &self,
        raw: Option<RawSpacecraftFields>,
    ) -> Result<RawSpacecraftFields, SceneError> {
        let defaults = raw.unwrap_or_default();
        if defaults.name.is_some() || defaults.position.is_some() {
            return Err(self.err(
                if defaults.name.is_some() {
                    "defaults.name"
                } else {
                    "defaults.position"
                },
                "a name or position cannot be a default; give it in each [[spacecraft]]",
            ));
        }
        if defaults.mass.is_some() && defaults.dry_mass.is_some() {
            return Err(self.err("defaults.dry_mass", MASS_AND_DRY_MASS));
        }
        for (field, v, unit) in [
            ("defaults.mass", defaults.mass, "kg"),
            ("defaults.dry_mass", defaults.dry_mass, "kg"),
            ("defaults.max_thrust", defaults.max_thrust, "N"),
            ("defaults.gamma", defaults.gamma, "s/m"),
            (
                "defaults.burn_rate",
                defaults.burn_rate,
                "a factor on gamma",
            ),
        ] {
            if let Some(v) = v {
                self.positive(field, v, unit)?;
            }
        }
        if let Some(f) = defaults.fuel {
            self.non_negative("defaults.fuel", f, "kg")?;
        }
        for (field, v, span) in [
            ("defaults.mass", defaults.mass, &MASS_KG),
            ("defaults.dry_mass", defaults.dry_mass, &MASS_KG),
            ("defaults.max_thrust", defaults.max_thrust, &THRUST_N),
            ("defaults.gamma", defaults.gamma, &GAMMA_S_PER_M),
            ("defaults.burn_rate", defaults.burn_rate, &BURN_RATE),
            ("defaults.fuel", defaults.fuel, &FUEL_KG),
        ] {
            if let Some(v) = v {
                self.within(field, v, span)?;
            }
        }
        Ok(defaults)
    }

    /// The listed spacecraft, then the drawn ones (at `drawn`, named [`drawn_name`], every other
    /// field from `[defaults]`), each checked; the first error in file order is reported.
    pub(crate) fn spacecraft(
        &self,
        listed: &[RawSpacecraftFields],
        drawn: &[[f64; 3]],
        defaults: &RawSpacecraftFields,
        control_period: f64,
    ) -> Result<Vec<Spacecraft>, SceneError> {
        let total = listed.len() + drawn.len();
        if total < 2 {
            return Err(self.err(
                "spacecraft",
                format!("{total} given; a formation needs at least two [[spacecraft]]"),
            ));
        }
        if total > MAX_SPACECRAFT {
            return Err(self.err(
                "spacecraft",
                format!("{total} given; at most {MAX_SPACECRAFT}"),
            ));
        }
        // The defaults' thrusters, checked once and shared by every spacecraft without its own.
        let default_set = match &defaults.thrusters {
            Some(t) => Some(self.thrusters("defaults.thrusters", t, control_period)?),
            None => None,
        };
        let mut out = Vec::with_capacity(total);
        // Only the listed names are kept: the drawn ones are distinct by construction.
        let mut names = std::collections::HashMap::new();
        for (i, s) in listed.iter().enumerate() {
            let name = self.spacecraft_name(i, s)?;
            if let Some(j) = names.insert(name.clone(), i) {
                return Err(self.duplicate_name(i, &name, j));
            }
            let mut sc = self.one_spacecraft(i, name, s, defaults)?;
            sc.thrusters = match &s.thrusters {
                Some(own) => {
                    let at = format!("spacecraft[{}].thrusters", i + 1);
                    Some(self.thrusters(&at, own, control_period)?)
                }
                None => default_set.clone(),
            };
            out.push(sc);
        }
        let clash = names
            .iter()
            .filter_map(|(name, &j)| Some((drawn_number(name, drawn.len())?, j)))
            .min();
        for (k, p) in drawn.iter().enumerate() {
            let (i, name) = (listed.len() + k, drawn_name(k + 1));
            if let Some((_, j)) = clash.filter(|&(number, _)| number == k + 1) {
                return Err(self.duplicate_name(i, &name, j));
            }
            let s = RawSpacecraftFields {
                position: Some(*p),
                ..RawSpacecraftFields::default()
            };
            let mut sc = self.one_spacecraft(i, name, &s, defaults)?;
            sc.thrusters = default_set.clone();
            out.push(sc);
        }
        self.all_or_no_thrusters(&out)?;
        self.apart(&out)?;
        self.formation_size(&out)?;
        Ok(out)
    }

    /// Thrusters for every spacecraft or for none: the planner models the whole formation one way.
    fn all_or_no_thrusters(&self, out: &[Spacecraft]) -> Result<(), SceneError> {
        if out.iter().all(|s| s.thrusters.is_none()) {
            return Ok(());
        }
        match out.iter().position(|s| s.thrusters.is_none()) {
            None => Ok(()),
            Some(i) => Err(self.err(
                format!("spacecraft[{}] ({}).thrusters", i + 1, out[i].name),
                "is missing while other spacecraft have thrusters; give [[spacecraft.thrusters]] here, or [[defaults.thrusters]] for every spacecraft without its own",
            )),
        }
    }

    /// Spacecraft `i` is called `name` as spacecraft `j` before it is.
    fn duplicate_name(&self, i: usize, name: &str, j: usize) -> SceneError {
        self.err(
            format!("spacecraft[{}] ({name}).name", i + 1),
            format!(
                "is also the name of spacecraft[{}]; names must be unique (a spacecraft without a name is called SC<index>)",
                j + 1
            ),
        )
    }

    /// Spacecraft `i`'s name (SC<i> when it has none), one printable line.
    fn spacecraft_name(&self, i: usize, s: &RawSpacecraftFields) -> Result<String, SceneError> {
        let name = s.name.clone().unwrap_or_else(|| format!("SC{}", i + 1));
        if name.trim().is_empty() {
            return Err(self.err(
                format!("spacecraft[{}].name", i + 1),
                "is empty; give a name or leave it out",
            ));
        }
        if name.chars().any(char::is_control) {
            return Err(self.err(
                format!("spacecraft[{}] ({name}).name", i + 1),
                "contains a control character (a newline, tab, ...); allowed: printable text",
            ));
        }
        Ok(name)
    }

    /// Spacecraft `i` of the list, with `[defaults]` for the fields it leaves out. A field's
    /// name is written only for an error (a million spacecraft are checked).
    fn one_spacecraft(
        &self,
        i: usize,
        name: String,
        s: &RawSpacecraftFields,
        defaults: &RawSpacecraftFields,
    ) -> Result<Spacecraft, SceneError> {
        let field = |leaf: &str| format!("spacecraft[{}] ({name}).{leaf}", i + 1);
        let Some(position) = s.position else {
            return Err(self.err(field("position"), "is missing; give [x, y, z] in metres"));
        };
        if !position.iter().all(|c| COORDINATE_M.contains(*c)) {
            let at = field("position");
            let p = self.finite3(&at, position, "m")?;
            self.coordinates(&at, p)?;
        }
        let get = |leaf: &str, own: Option<f64>, default: Option<f64>| {
            own.or(default)
                .ok_or_else(|| self.err(field(leaf), "is missing; give it here or in [defaults]"))
        };
        // `zero`: whether 0 is allowed (fuel); the messages of `positive` / `non_negative`,
        // then of `within`.
        let quantity = |leaf: &str, value: f64, unit: &str, span: &Span, zero: bool| {
            let signed = if zero { value >= 0.0 } else { value > 0.0 };
            if signed && span.contains(value) {
                return Ok(value);
            }
            let at = field(leaf);
            let value = if zero {
                self.non_negative(&at, value, unit)?
            } else {
                self.positive(&at, value, unit)?
            };
            self.within(&at, value, span)
        };
        // A spacecraft's own mass or dry mass, else the defaults'; never both in one table.
        let own = s.mass.is_some() || s.dry_mass.is_some();
        let (mass, dry_mass) = if own {
            (s.mass, s.dry_mass)
        } else {
            (defaults.mass, defaults.dry_mass)
        };
        let (mass, dry_mass) = match (mass, dry_mass) {
            (Some(_), Some(_)) => return Err(self.err(field("dry_mass"), MASS_AND_DRY_MASS)),
            (None, Some(dry)) => (
                None,
                Some(quantity("dry_mass", dry, "kg", &MASS_KG, false)?),
            ),
            (mass, None) => {
                let mass = get("mass", mass, None)?;
                (Some(quantity("mass", mass, "kg", &MASS_KG, false)?), None)
            }
        };
        let max_thrust = get("max_thrust", s.max_thrust, defaults.max_thrust)?;
        let max_thrust = quantity("max_thrust", max_thrust, "N", &THRUST_N, false)?;
        let fuel = get("fuel", s.fuel, defaults.fuel)?;
        let fuel = quantity("fuel", fuel, "kg", &FUEL_KG, true)?;
        // With a dry mass, the rotation is planned with the wet mass at the start.
        let mass = mass.unwrap_or_else(|| dry_mass.unwrap_or(0.0) + fuel);
        let gamma = get("gamma", s.gamma, defaults.gamma)?;
        let gamma = quantity("gamma", gamma, "s/m", &GAMMA_S_PER_M, false)?;
        let burn_rate = s.burn_rate.or(defaults.burn_rate).unwrap_or(1.0);
        let burn_rate = quantity(
            "burn_rate",
            burn_rate,
            "a factor on gamma",
            &BURN_RATE,
            false,
        )?;
        Ok(Spacecraft {
            name,
            position: Vector3::from(position),
            mass,
            max_thrust,
            fuel,
            gamma,
            burn_rate,
            dry_mass,
            thrusters: None,
        })
    }

    /// The drawn spacecraft's positions, uniform in the box; they are named S00001... and every
    /// other field comes from [defaults].
    pub(crate) fn random_positions(
        &self,
        r: &RawRandomSpacecraft,
        listed: usize,
    ) -> Result<Vec<[f64; 3]>, SceneError> {
        let at = "random_spacecraft";
        if r.count == 0 || listed + r.count > MAX_SPACECRAFT {
            return Err(self.err(
                format!("{at}.count"),
                format!(
                    "is {}; allowed: 1 to {} (with the listed spacecraft)",
                    r.count,
                    MAX_SPACECRAFT - listed
                ),
            ));
        }
        if !r.extent.iter().all(|e| e.is_finite() && *e >= 0.0)
            || r.extent.iter().all(|e| *e == 0.0)
        {
            return Err(self.err(
                format!("{at}.extent"),
                format!(
                    "is {:?}; allowed: half-sizes [x, y, z] >= 0 m, not all zero",
                    r.extent
                ),
            ));
        }
        let centre = self.finite3(&format!("{at}.centre"), r.centre.unwrap_or([0.0; 3]), "m")?;
        let centre = self.coordinates(&format!("{at}.centre"), centre)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r.seed);
        let mut coordinate = |half: f64| half * (2.0 * rng.random::<f64>() - 1.0);
        Ok((0..r.count)
            .map(|_| {
                let offset = Vector3::new(
                    coordinate(r.extent[0]),
                    coordinate(r.extent[1]),
                    coordinate(r.extent[2]),
                );
                let p = centre + offset;
                [p.x, p.y, p.z]
            })
            .collect())
    }

    /// Sets each spacecraft's position from [`SceneEdit::Positions`]: one for each spacecraft,
    /// the listed ones first, then the drawn ones.
    pub(crate) fn replace_positions(
        &self,
        listed: &mut [RawSpacecraftFields],
        drawn: &mut [[f64; 3]],
        positions: &[[f64; 3]],
    ) -> Result<(), SceneError> {
        if positions.len() != listed.len() + drawn.len() {
            return Err(self.err(
                "spacecraft.position",
                format!(
                    "{} positions given for {} spacecraft; allowed: one [x, y, z] for each",
                    positions.len(),
                    listed.len() + drawn.len()
                ),
            ));
        }
        let (first, rest) = positions.split_at(listed.len());
        for (s, p) in listed.iter_mut().zip(first) {
            s.position = Some(*p);
        }
        drawn.copy_from_slice(rest);
        Ok(())
    }
}

/// The name of the `number`-th drawn spacecraft (from 1): S00001, ..., S99999, S100000, ...
/// written without the formatting machinery (a million of them are named).
fn drawn_name(number: usize) -> String {
    let mut digits = [b'0'; 20];
    let (mut n, mut at) = (number, digits.len());
    while n > 0 || at > digits.len() - 5 {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
    }
    let mut name = String::with_capacity(1 + digits.len() - at);
    name.push('S');
    name.extend(digits[at..].iter().map(|&d| char::from(d)));
    name
}

/// Which of `count` drawn spacecraft is called `name`, if one is (from 1).
fn drawn_number(name: &str, count: usize) -> Option<usize> {
    let digits = name.strip_prefix('S')?;
    if digits.len() < 5 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let number: usize = digits.parse().ok()?;
    (1..=count)
        .contains(&number)
        .then_some(number)
        .filter(|&n| drawn_name(n) == name)
}
