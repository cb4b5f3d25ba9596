//! `pivot plan --json`: the plan as one pretty-printed JSON object, streamed as it is serialised.

use std::io::Write;

use serde::Serialize;

use super::orbit::{EnvironmentReport, RotationOrbitKeys, holding_of};
use crate::scene::Scene;
use crate::sim::capability::{
    HardwareModel, relaxes_hardware, sequence_thrust_capability_used, thrust_capability_used,
};
use crate::sim::engine::DryEvent;
use crate::sim::plan::{ManeuverPlan, RotationPlan};

/// The plan as one pretty-printed JSON object (the keys `pivot plan --json` promises), written
/// through `out` as it is serialised: no JSON tree of the plan is built. The keys come in
/// sorted order, as `serde_json::Value`'s map printed them before; the layout is serde_json's
/// pretty one, byte for byte. The spacecraft rows are formatted in blocks on every thread and
/// written in order, so the output does not depend on the thread count.
pub fn write_plan_json(
    scene: &Scene,
    plan: &ManeuverPlan,
    out: &mut impl Write,
) -> serde_json::Result<()> {
    let top = PlanJson::of(scene, plan);
    write_object(out, &top.entries(), 0)?;
    out.write_all(b"\n").map_err(serde_json::Error::io)
}

/// One value of a JSON report, borrowed from the plan.
enum Field<'a> {
    Num(f64),
    Case(u8),
    Vec3([f64; 3]),
    Text(&'a str),
    /// One rotation's fuel, spacecraft by spacecraft (with the hardware's numbers, if any).
    Fuel(&'a ManeuverPlan, &'a RotationPlan, Option<Vec<f64>>),
    /// The fuel over the whole sequence (`used` is each spacecraft's total burnt).
    Totals(&'a ManeuverPlan, &'a [f64], Option<Vec<f64>>),
    Dry(&'a [DryEvent]),
    Hardware(HardwareModel),
    Environment(EnvironmentReport),
    Rotations(&'a ManeuverPlan),
}

/// A JSON object as its entries, kept sorted by key.
struct Entries<'a>(Vec<(&'static str, Field<'a>)>);

impl<'a> Entries<'a> {
    fn new(mut entries: Vec<(&'static str, Field<'a>)>) -> Self {
        entries.sort_by_key(|(k, _)| *k);
        Entries(entries)
    }

    /// One rotation's entries (the keys of [`RotationReport`]).
    fn rotation(plan: &'a ManeuverPlan, r: &'a RotationPlan) -> Self {
        let v = |v: &nalgebra::Vector3<f64>| Field::Vec3([v.x, v.y, v.z]);
        let limiting = &plan.spacecraft[r.limiting_spacecraft].name;
        let orbit = RotationOrbitKeys::of(r);
        let mut entries = vec![];
        if let Some(p) = orbit.rotation_point_free_space {
            entries.push(("rotation_point_free_space", Field::Vec3(p)));
        }
        for (key, value) in [
            ("rotation_point_shift", orbit.rotation_point_shift),
            (
                "fuel_used_total_free_space_point",
                orbit.fuel_used_total_free_space_point,
            ),
            ("fuel_saved", orbit.fuel_saved),
            ("cost_free_space_point", orbit.cost_free_space_point),
        ] {
            if let Some(x) = value {
                entries.push((key, Field::Num(x)));
            }
        }
        entries.extend(vec![
            ("rotation_point", v(&r.rotation_point)),
            ("rotation_point_final", v(&r.rotation_point_final)),
            (
                "centre_of_inverse_fuel_mass",
                v(&r.centre_of_inverse_fuel_mass),
            ),
            ("limiting_spacecraft", Field::Text(limiting)),
            ("axis", v(&r.rotation.axis)),
            ("angle_deg", Field::Num(r.rotation.angle.to_degrees())),
            ("duration", Field::Num(r.profile.duration)),
            ("pulse_fraction", Field::Num(r.profile.pulse_fraction())),
            ("root_case", Field::Case(r.root_case.number())),
            ("pulse_width", Field::Num(r.profile.pulse_width)),
            (
                "angular_acceleration",
                Field::Num(r.profile.angular_acceleration),
            ),
            ("tf_min", Field::Num(r.tf_min)),
            ("tf_min_recursion", Field::Num(r.tf_min_recursion)),
            ("tf4", Field::Num(r.tf4)),
            ("k", Field::Num(r.k)),
            ("cost", Field::Num(r.cost)),
            ("fuel_used_total", Field::Num(r.fuel_used.iter().sum())),
            ("spacecraft", Field::Fuel(plan, r, capability(plan, r))),
            ("ran_dry", Field::Dry(&r.dry)),
        ]);
        Entries::new(entries)
    }
}

/// `pivot plan --json`: a single rotation's entries at the top, or a sequence's totals, and
/// the scene's, in both cases.
struct PlanJson<'a> {
    scene: &'a Scene,
    plan: &'a ManeuverPlan,
    used: Vec<f64>,
}

impl<'a> PlanJson<'a> {
    fn of(scene: &'a Scene, plan: &'a ManeuverPlan) -> Self {
        PlanJson {
            scene,
            plan,
            used: plan.cumulative_fuel_used(),
        }
    }

    fn entries(&self) -> Entries<'_> {
        let plan = self.plan;
        let mut top = match &plan.rotations[..] {
            [r] => Entries::rotation(plan, r).0,
            _ => vec![
                (
                    "spacecraft",
                    Field::Totals(plan, &self.used, sequence_capability(plan)),
                ),
                ("fuel_used_total", Field::Num(self.used.iter().sum())),
            ],
        };
        if let Some(e) = EnvironmentReport::of(&plan.settings.environment) {
            top.push(("environment", Field::Environment(e)));
        }
        if relaxes_hardware(plan) {
            top.push((
                "hardware",
                Field::Hardware(HardwareModel::of(&plan.spacecraft)),
            ));
        }
        top.extend([
            ("scene", Field::Text(&self.scene.name)),
            ("file", Field::Text(&self.scene.file)),
            ("model", Field::Text(plan.settings.model.as_str())),
            ("mu", Field::Num(plan.settings.mu)),
            ("duration_total", Field::Num(plan.duration())),
            ("rotations", Field::Rotations(plan)),
        ]);
        Entries::new(top)
    }
}

/// serde_json's pretty layout (two spaces a level, as `PrettyFormatter`) from `level`: a value
/// written with it alone comes out byte for byte as it would inside the whole document.
struct Pretty {
    level: usize,
    has_value: bool,
}

fn indent<W: ?Sized + Write>(w: &mut W, level: usize) -> std::io::Result<()> {
    (0..level).try_for_each(|_| w.write_all(b"  "))
}

impl Pretty {
    /// `[` or `{`: one level deeper, nothing in it yet.
    fn open<W: ?Sized + Write>(&mut self, w: &mut W, bracket: &[u8]) -> std::io::Result<()> {
        self.level += 1;
        self.has_value = false;
        w.write_all(bracket)
    }

    /// `]` or `}`: on a line of its own unless empty.
    fn close<W: ?Sized + Write>(&mut self, w: &mut W, bracket: &[u8]) -> std::io::Result<()> {
        self.level -= 1;
        if self.has_value {
            w.write_all(b"\n")?;
            indent(w, self.level)?;
        }
        w.write_all(bracket)
    }

    /// Before an element or a key: a new line, after a comma unless first.
    fn item<W: ?Sized + Write>(&self, w: &mut W, first: bool) -> std::io::Result<()> {
        w.write_all(if first { b"\n" } else { b",\n" })?;
        indent(w, self.level)
    }
}

impl serde_json::ser::Formatter for Pretty {
    fn begin_array<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.open(w, b"[")
    }

    fn end_array<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"]")
    }

    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.item(w, first)
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.open(w, b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.close(w, b"}")
    }

    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.item(w, first)
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _w: &mut W) -> std::io::Result<()> {
        self.has_value = true;
        Ok(())
    }
}

/// `v` in the pretty layout, as the value of an entry or element at `level`.
fn write_value<W: Write, T: Serialize + ?Sized>(
    out: &mut W,
    v: &T,
    level: usize,
) -> serde_json::Result<()> {
    let pretty = Pretty {
        level,
        has_value: false,
    };
    v.serialize(&mut serde_json::Serializer::with_formatter(out, pretty))
}

/// An object of `entries` as the value at `level`.
fn write_object(out: &mut impl Write, entries: &Entries, level: usize) -> serde_json::Result<()> {
    let io = serde_json::Error::io;
    out.write_all(b"{").map_err(io)?;
    for (n, (key, field)) in entries.0.iter().enumerate() {
        out.write_all(if n == 0 { b"\n" } else { b",\n" })
            .map_err(io)?;
        indent(out, level + 1).map_err(io)?;
        serde_json::to_writer(&mut *out, key)?;
        out.write_all(b": ").map_err(io)?;
        write_field(out, field, level + 1)?;
    }
    if !entries.0.is_empty() {
        out.write_all(b"\n").map_err(io)?;
        indent(out, level).map_err(io)?;
    }
    out.write_all(b"}").map_err(io)
}

/// One entry's value at `level`.
fn write_field(out: &mut impl Write, field: &Field, level: usize) -> serde_json::Result<()> {
    match *field {
        Field::Num(x) => write_value(out, &x, level),
        Field::Case(c) => write_value(out, &c, level),
        Field::Vec3(v) => write_value(out, &v, level),
        Field::Text(t) => write_value(out, t, level),
        Field::Fuel(plan, r, ref used) => write_rows(out, plan.spacecraft.len(), level, |i| {
            let c = &plan.spacecraft[i];
            FuelRow {
                distance_to_axis: r.distances[i],
                fuel_final: r.fuel_final[i],
                fuel_initial: r.fuel_initial[i],
                fuel_used: r.fuel_used[i],
                holding_fuel_per_day: holding_of(r, i).0,
                holding_fuel_per_day_before: holding_of(r, i).1,
                mass_final: used.as_ref().map(|_| c.mass_with(r.fuel_final[i])),
                mass_initial: used.as_ref().map(|_| c.mass_with(r.fuel_initial[i])),
                name: &c.name,
                thrust_capability_used: used.as_ref().map(|u| u[i]),
            }
        }),
        Field::Totals(plan, used, ref capability) => write_rows(out, used.len(), level, |i| {
            let c = &plan.spacecraft[i];
            TotalRow {
                fuel_final: c.fuel - used[i],
                fuel_initial: c.fuel,
                fuel_used: used[i],
                mass_final: capability.as_ref().map(|_| c.mass_with(c.fuel - used[i])),
                mass_initial: capability.as_ref().map(|_| c.mass_with(c.fuel)),
                name: &c.name,
                thrust_capability_used: capability.as_ref().map(|u| u[i]),
            }
        }),
        Field::Dry(dry) => write_value(out, &DryRows(dry), level),
        Field::Hardware(h) => write_value(out, &h, level),
        Field::Environment(ref e) => write_value(out, e, level),
        Field::Rotations(plan) => {
            let io = serde_json::Error::io;
            if plan.rotations.is_empty() {
                return out.write_all(b"[]").map_err(io);
            }
            out.write_all(b"[").map_err(io)?;
            for (n, r) in plan.rotations.iter().enumerate() {
                out.write_all(if n == 0 { b"\n" } else { b",\n" })
                    .map_err(io)?;
                indent(out, level + 1).map_err(io)?;
                write_object(out, &Entries::rotation(plan, r), level + 1)?;
            }
            out.write_all(b"\n").map_err(io)?;
            indent(out, level).map_err(io)?;
            out.write_all(b"]").map_err(io)
        }
    }
}

/// A rotation's thrust capability used per spacecraft, where the plan relaxes the papers'
/// hardware (the rows then also hold the masses).
fn capability(plan: &ManeuverPlan, r: &RotationPlan) -> Option<Vec<f64>> {
    relaxes_hardware(plan).then(|| thrust_capability_used(plan, r, &plan.spacecraft))
}

/// [`capability`] over the whole sequence.
fn sequence_capability(plan: &ManeuverPlan) -> Option<Vec<f64>> {
    relaxes_hardware(plan).then(|| sequence_thrust_capability_used(plan))
}

/// Rows a block of the JSON's spacecraft array holds: formatted in a buffer on one thread.
const JSON_ROWS_PER_BLOCK: usize = 4096;

/// The array of `row(0..n)` at `level`: blocks formatted in parallel (a few per thread at a
/// time, so that only those are held) and written in order.
fn write_rows<R: Serialize>(
    out: &mut impl Write,
    n: usize,
    level: usize,
    row: impl Fn(usize) -> R + Sync,
) -> serde_json::Result<()> {
    use rayon::prelude::*;
    let io = serde_json::Error::io;
    if n == 0 {
        return out.write_all(b"[]").map_err(io);
    }
    let block = |b: usize| -> serde_json::Result<Vec<u8>> {
        let rows = b * JSON_ROWS_PER_BLOCK..((b + 1) * JSON_ROWS_PER_BLOCK).min(n);
        let mut buf = Vec::with_capacity(rows.len() * 256);
        for i in rows {
            buf.extend_from_slice(if i == 0 { b"\n" } else { b",\n" });
            indent(&mut buf, level + 1).map_err(io)?;
            write_value(&mut buf, &row(i), level + 1)?;
        }
        Ok(buf)
    };
    out.write_all(b"[").map_err(io)?;
    let blocks = n.div_ceil(JSON_ROWS_PER_BLOCK);
    let at_once = 4 * rayon::current_num_threads();
    for first in (0..blocks).step_by(at_once) {
        let group = first..(first + at_once).min(blocks);
        let written: Vec<_> = group.into_par_iter().map(block).collect();
        for buf in written {
            out.write_all(&buf?).map_err(io)?;
        }
    }
    out.write_all(b"\n").map_err(io)?;
    indent(out, level).map_err(io)?;
    out.write_all(b"]").map_err(io)
}

/// A spacecraft's row of a rotation (keys sorted, as [`SpacecraftReport`] printed through a map).
#[derive(Serialize)]
struct FuelRow<'a> {
    distance_to_axis: f64,
    fuel_final: f64,
    fuel_initial: f64,
    fuel_used: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    holding_fuel_per_day: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    holding_fuel_per_day_before: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mass_final: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mass_initial: Option<f64>,
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    thrust_capability_used: Option<f64>,
}

/// A spacecraft's fuel over a sequence.
#[derive(Serialize)]
struct TotalRow<'a> {
    fuel_final: f64,
    fuel_initial: f64,
    fuel_used: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    mass_final: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mass_initial: Option<f64>,
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    thrust_capability_used: Option<f64>,
}

/// A [`DryEvent`] with its keys sorted.
#[derive(Serialize)]
struct DryRow<'a> {
    name: &'a str,
    rotation: usize,
    spacecraft: usize,
    t: f64,
}

/// The tanks that ran dry, each as a [`DryRow`].
pub(super) struct DryRows<'a>(pub(super) &'a [DryEvent]);

impl Serialize for DryRows<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|d| DryRow {
            name: &d.name,
            rotation: d.rotation,
            spacecraft: d.spacecraft,
            t: d.t,
        }))
    }
}
