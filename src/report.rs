//! Text and JSON reports of plans and simulations.

use std::fmt::Write as _;
use std::io::Write;

use serde::Serialize;

use crate::limits;
use crate::scene::Scene;
use crate::sim::closed_loop::{
    SimulatedSpacecraft, SimulationOptions, SimulationResult, StreamedRun, simulate_streaming,
};
use crate::sim::engine::{DryEvent, Sample, SampleSpacecraft};
use crate::sim::model::{Cost, Model};
use crate::sim::plan::{ManeuverPlan, RotationPlan};
use crate::sim::snapshot::{Timeline, TimelineInfo};

fn v3(v: &nalgebra::Vector3<f64>) -> String {
    crate::format::fmt_vec3(*v, 3)
}

/// The plan as text: one block per rotation, then totals.
pub fn plan_text(scene: &Scene, plan: &ManeuverPlan) -> String {
    let mut s = String::new();
    let names: Vec<&str> = plan.spacecraft.iter().map(|s| s.name.as_str()).collect();
    plan_header(&mut s, scene, plan);
    for r in &plan.rotations {
        rotation_block(&mut s, plan, r, &names);
    }
    if plan.rotations.len() > 1 {
        sequence_totals(&mut s, plan, &names);
    }
    s
}

/// The scene, the model and its settings.
fn plan_header(s: &mut String, scene: &Scene, plan: &ManeuverPlan) {
    let settings = &plan.settings;
    let _ = writeln!(s, "{}  ({})", scene.name, scene.file);
    let _ = writeln!(
        s,
        "model {}, cost {}, mu = {}, {} spacecraft, {} rotation{}{}",
        settings.model,
        match settings.cost {
            Cost::Entropy => "entropy (eq. 2)",
            Cost::Pairwise => "pairwise (eq. 3)",
        },
        settings.mu,
        plan.spacecraft.len(),
        plan.rotations.len(),
        if plan.rotations.len() == 1 { "" } else { "s" },
        // The dynamic point is not searched for.
        match settings.model {
            Model::AccDynamic => String::new(),
            _ => format!(", search {}", settings.search),
        }
    );
}

/// One rotation: where the point is, the profile, t_f,min, J and each spacecraft's fuel.
fn rotation_block(s: &mut String, plan: &ManeuverPlan, r: &RotationPlan, names: &[&str]) {
    let settings = &plan.settings;
    let z = r.rotation.axis;
    let _ = writeln!(
        s,
        "\nrotation {} of {}: {:.3} deg about [{:.4}, {:.4}, {:.4}], t_f = {:.1} s{}",
        r.index + 1,
        plan.rotations.len(),
        r.rotation.angle.to_degrees(),
        z.x,
        z.y,
        z.z,
        r.profile.duration,
        if settings.model == Model::AccFixed && settings.lambda > 0.0 {
            format!(
                " (from the fuel/time trade-off, lambda = {})",
                settings.lambda
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(s, "  rotation point          {} m", v3(&r.rotation_point));
    if settings.model == Model::AccDynamic {
        let _ = writeln!(
            s,
            "  rotation point at end   {} m",
            v3(&r.rotation_point_final)
        );
    }
    let _ = writeln!(
        s,
        "  centre of inverse fuel  {} m (eq. 17)",
        v3(&r.centre_of_inverse_fuel_mass)
    );
    let _ = writeln!(
        s,
        "  limiting spacecraft     {} (||d|| = {:.3} m)",
        names[r.limiting_spacecraft], r.distances[r.limiting_spacecraft]
    );
    let _ = writeln!(
        s,
        "  pulse fraction c        {:.9} (case {}: {})",
        r.profile.pulse_fraction(),
        r.root_case.number(),
        r.root_case.describe()
    );
    let _ = writeln!(
        s,
        "  pulse width t_w         {:.3} s",
        r.profile.pulse_width
    );
    let _ = writeln!(
        s,
        "  angular acceleration    {:.6e} rad/s^2",
        r.profile.angular_acceleration
    );
    let _ = writeln!(
        s,
        "  t_f,min                 {:.3} s at this rotation point (recursion (14)-(15): {:.3} s), t_f,4 = {:.3} s",
        r.tf_min, r.tf_min_recursion, r.tf4
    );
    let _ = writeln!(s, "  cost J                  {:.9e}", r.cost);
    fuel_table(s, r, names);
    // A summarised report names as many dry tanks as it lists spacecraft.
    let shown = match names.len() {
        n if n > limits::TEXT_REPORT_SPACECRAFT_MAX => limits::TEXT_REPORT_LIMITING_LISTED,
        n => n,
    };
    for d in r.dry.iter().take(shown) {
        let _ = writeln!(s, "  ran dry: {} at t = {:.1} s", d.name, d.t);
    }
    if r.dry.len() > shown {
        let more = grouped(r.dry.len() - shown);
        let _ = writeln!(s, "  ... {more} more ran dry; use --json for all");
    }
}

/// Each spacecraft's distance and fuel before, burnt and after one rotation, and the totals;
/// beyond the cap, the statistics and only the spacecraft with the least fuel left.
fn fuel_table(s: &mut String, r: &RotationPlan, names: &[&str]) {
    let listed = listed(&r.fuel_final);
    if listed.len() < names.len() {
        spread_line(s, "burnt per spacecraft", &r.fuel_used, names);
        spread_line(s, "left per spacecraft", &r.fuel_final, names);
        let _ = writeln!(s, "  the {} with the least fuel left:", listed.len());
    }
    let width = listed
        .iter()
        .map(|&i| names[i].len())
        .max()
        .unwrap_or(4)
        .max(10);
    let _ = writeln!(
        s,
        "  {:<width$}  {:>12}  {:>14}  {:>14}  {:>14}",
        "spacecraft", "||d|| (m)", "before (kg)", "burnt (kg)", "after (kg)"
    );
    for &i in &listed {
        let _ = writeln!(
            s,
            "  {:<width$}  {:>12.3}  {:>14.9}  {:>14.9}  {:>14.9}",
            names[i], r.distances[i], r.fuel_initial[i], r.fuel_used[i], r.fuel_final[i]
        );
    }
    let (a, b, c): (f64, f64, f64) = (
        r.fuel_initial.iter().sum(),
        r.fuel_used.iter().sum(),
        r.fuel_final.iter().sum(),
    );
    let _ = writeln!(
        s,
        "  {:<width$}  {:>12}  {:>14.9}  {:>14.9}  {:>14.9}",
        "total", "", a, b, c
    );
    not_listed(s, names.len() - listed.len());
}

/// The spacecraft a text report lists: all of them up to the cap, beyond it the
/// [`limits::TEXT_REPORT_LIMITING_LISTED`] with the least fuel `left`.
fn listed(left: &[f64]) -> Vec<usize> {
    if left.len() <= limits::TEXT_REPORT_SPACECRAFT_MAX {
        (0..left.len()).collect()
    } else {
        least(left, limits::TEXT_REPORT_LIMITING_LISTED)
    }
}

/// The indices of the `k` smallest `values`, smallest first; ties keep the lower index first.
fn least(values: &[f64], k: usize) -> Vec<usize> {
    let mut best: Vec<usize> = Vec::with_capacity(k + 1);
    for (i, v) in values.iter().enumerate() {
        if k == 0 || (best.len() == k && values[best[k - 1]].total_cmp(v).is_le()) {
            continue;
        }
        let at = best.partition_point(|&j| values[j].total_cmp(v).is_le());
        best.insert(at, i);
        best.truncate(k);
    }
    best
}

/// One line of statistics of `values` (kg): the least and the most and whose, and the mean.
fn spread_line(s: &mut String, label: &str, values: &[f64], names: &[&str]) {
    let (mut lo, mut hi) = (0, 0);
    for (i, v) in values.iter().enumerate() {
        if v.total_cmp(&values[lo]).is_lt() {
            lo = i;
        }
        if v.total_cmp(&values[hi]).is_gt() {
            hi = i;
        }
    }
    let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
    let (min, max) = (values.get(lo), values.get(hi));
    let _ = writeln!(
        s,
        "  {label:<22}  min {:.9} kg ({}), mean {mean:.9} kg, max {:.9} kg ({})",
        min.copied().unwrap_or(0.0),
        names.get(lo).unwrap_or(&"-"),
        max.copied().unwrap_or(0.0),
        names.get(hi).unwrap_or(&"-"),
    );
}

/// The line saying how many spacecraft a summarised report left out (none: no line).
fn not_listed(s: &mut String, more: usize) {
    if more > 0 {
        let _ = writeln!(
            s,
            "  ... {} more spacecraft not listed; use --json for all",
            grouped(more)
        );
    }
}

/// `n` with its digits in groups of three: 999 990.
fn grouped(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() * 4 / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// A sequence's fuel over all its rotations (beyond the cap: those with the least fuel left).
fn sequence_totals(s: &mut String, plan: &ManeuverPlan, names: &[&str]) {
    let used = plan.cumulative_fuel_used();
    let left: Vec<f64> = (0..names.len())
        .map(|i| plan.spacecraft[i].fuel - used[i])
        .collect();
    let _ = writeln!(
        s,
        "\nsequence: {} rotations in {:.1} s",
        plan.rotations.len(),
        plan.duration()
    );
    let listed = listed(&left);
    if listed.len() < names.len() {
        spread_line(s, "burnt per spacecraft", &used, names);
        spread_line(s, "left per spacecraft", &left, names);
        let _ = writeln!(s, "  the {} with the least fuel left:", listed.len());
    }
    for &i in &listed {
        let _ = writeln!(
            s,
            "  {:<10}  before {:>14.9}  burnt {:>14.9}  after {:>14.9} kg",
            names[i], plan.spacecraft[i].fuel, used[i], left[i]
        );
    }
    let _ = writeln!(s, "  total burnt {:.9} kg", used.iter().sum::<f64>());
    not_listed(s, names.len() - listed.len());
}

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
    /// One rotation's fuel, spacecraft by spacecraft.
    Fuel(&'a ManeuverPlan, &'a RotationPlan),
    /// The fuel over the whole sequence (`used` is each spacecraft's total burnt).
    Totals(&'a ManeuverPlan, &'a [f64]),
    Dry(&'a [DryEvent]),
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
        Entries::new(vec![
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
            ("spacecraft", Field::Fuel(plan, r)),
            ("ran_dry", Field::Dry(&r.dry)),
        ])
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
                ("spacecraft", Field::Totals(plan, &self.used)),
                ("fuel_used_total", Field::Num(self.used.iter().sum())),
            ],
        };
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
        Field::Fuel(plan, r) => write_rows(out, plan.spacecraft.len(), level, |i| FuelRow {
            distance_to_axis: r.distances[i],
            fuel_final: r.fuel_final[i],
            fuel_initial: r.fuel_initial[i],
            fuel_used: r.fuel_used[i],
            name: &plan.spacecraft[i].name,
        }),
        Field::Totals(plan, used) => write_rows(out, used.len(), level, |i| {
            let c = &plan.spacecraft[i];
            TotalRow {
                fuel_final: c.fuel - used[i],
                fuel_initial: c.fuel,
                fuel_used: used[i],
                name: &c.name,
            }
        }),
        Field::Dry(dry) => write_value(out, &DryRows(dry), level),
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
    name: &'a str,
}

/// A spacecraft's fuel over a sequence.
#[derive(Serialize)]
struct TotalRow<'a> {
    fuel_final: f64,
    fuel_initial: f64,
    fuel_used: f64,
    name: &'a str,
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
struct DryRows<'a>(&'a [DryEvent]);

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

/// A short text summary of a closed-loop run.
pub fn simulation_text(result: &SimulationResult) -> String {
    let samples = result.timeline.samples().len();
    let duration = result.timeline.info().duration();
    run_text(
        samples,
        duration,
        result.max_tracking_error,
        &result.summary(),
    )
}

/// [`simulation_text`] of a run whose samples were streamed (the same text).
pub fn streamed_simulation_text(run: &StreamedRun) -> String {
    let duration = run.info.duration();
    run_text(
        run.samples,
        duration,
        run.max_tracking_error,
        &run.summary(),
    )
}

fn run_text(samples: usize, duration: f64, error: f64, summary: &[SimulatedSpacecraft]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "closed loop: {samples} samples over {duration:.1} s, largest tracking error {error:.3e} m",
    );
    for sc in summary {
        let _ = writeln!(
            s,
            "  {:<10}  before {:>14.9}  burnt {:>14.9}  after {:>14.9} kg{}",
            sc.name,
            sc.fuel_initial,
            sc.fuel_used,
            sc.fuel_final,
            sc.ran_dry_at
                .map(|t| format!("  RAN DRY at t = {t:.1} s"))
                .unwrap_or_default()
        );
    }
    let total: f64 = summary.iter().map(|s| s.fuel_used).sum();
    let _ = writeln!(s, "  total burnt {total:.9} kg");
    s
}

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The closed-loop time series as CSV: one row per sample.
pub fn write_simulation_csv(
    result: &SimulationResult,
    out: &mut impl Write,
) -> std::io::Result<()> {
    let info = result.timeline.info();
    write_csv_header(info, out)?;
    write_csv_rows(&info.rotation_boundaries, result.timeline.samples(), out)
}

/// `pivot simulate --csv`: the plan flown in closed loop ([`simulate_streaming`]) with the CSV
/// of [`write_simulation_csv`] written as it goes, each rotation's rows as soon as it is flown;
/// no sample is kept after its rows are written.
pub fn stream_simulation_csv(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    on_rotation_done: &mut dyn FnMut(usize),
    out: &mut dyn Write,
) -> std::io::Result<StreamedRun> {
    let info = crate::sim::timeline::info_for(plan);
    write_csv_header(&info, out)?;
    let bounds = &info.rotation_boundaries;
    let mut rows = |samples: &[Sample]| write_csv_rows(bounds, samples, out);
    simulate_streaming(plan, options, on_rotation_done, &mut rows)
}

/// The CSV's first line: the columns of the point, then each spacecraft's.
fn write_csv_header(info: &TimelineInfo, out: &mut (impl Write + ?Sized)) -> std::io::Result<()> {
    let mut header = String::from(
        "t,rotation,phase,angle_turned_deg,rotation_point_x,rotation_point_y,rotation_point_z,rotation_point_vx,rotation_point_vy,rotation_point_vz",
    );
    for n in &info.spacecraft_names {
        for f in [
            "x", "y", "z", "vx", "vy", "vz", "thrust_x", "thrust_y", "thrust_z", "fuel", "dry",
        ] {
            let _ = write!(header, ",{}", csv_field(&format!("{n}_{f}")));
        }
    }
    writeln!(out, "{header}")
}

/// One CSV row per sample; `bounds` are the rotations' boundaries (a row's rotation).
fn write_csv_rows(
    bounds: &[f64],
    samples: &[Sample],
    out: &mut (impl Write + ?Sized),
) -> std::io::Result<()> {
    for s in samples {
        let k = bounds
            .partition_point(|b| *b <= s.t)
            .saturating_sub(1)
            .min(bounds.len().saturating_sub(2));
        let mut row = format!(
            "{},{},{},{},{},{},{},{},{},{}",
            s.t,
            k + 1,
            s.phase.label(),
            s.angle_turned.to_degrees(),
            s.rotation_point.x,
            s.rotation_point.y,
            s.rotation_point.z,
            s.rotation_point_velocity.x,
            s.rotation_point_velocity.y,
            s.rotation_point_velocity.z
        );
        for sc in &s.spacecraft {
            let _ = write!(
                row,
                ",{},{},{},{},{},{},{},{},{},{},{}",
                sc.position.x,
                sc.position.y,
                sc.position.z,
                sc.velocity.x,
                sc.velocity.y,
                sc.velocity.z,
                sc.thrust.x,
                sc.thrust.y,
                sc.thrust.z,
                sc.fuel,
                u8::from(sc.dry)
            );
        }
        writeln!(out, "{row}")?;
    }
    Ok(())
}

/// The closed-loop time series as one compact JSON object, written through `out` as it is
/// serialised (no JSON tree of the samples is built); keys in sorted order, as
/// `serde_json::Value`'s map printed them before.
pub fn write_simulation_json(
    result: &SimulationResult,
    out: &mut impl Write,
) -> serde_json::Result<()> {
    let info = result.timeline.info();
    let summary = result.summary();
    let report = SimulationJson {
        max_tracking_error: result.max_tracking_error,
        model: info.model,
        ran_dry: DryRows(&result.dry),
        rotation_boundaries: &info.rotation_boundaries,
        samples: Samples(result.timeline.samples()),
        scene: &info.scene_name,
        spacecraft: summary
            .iter()
            .map(|c| SimulatedRow {
                fuel_final: c.fuel_final,
                fuel_initial: c.fuel_initial,
                fuel_used: c.fuel_used,
                name: &c.name,
                ran_dry_at: c.ran_dry_at,
            })
            .collect(),
        spacecraft_names: &info.spacecraft_names,
    };
    serde_json::to_writer(out, &report)
}

/// `pivot simulate --json`, its keys sorted.
#[derive(Serialize)]
struct SimulationJson<'a> {
    max_tracking_error: f64,
    model: Model,
    ran_dry: DryRows<'a>,
    rotation_boundaries: &'a [f64],
    samples: Samples<'a>,
    scene: &'a str,
    spacecraft: Vec<SimulatedRow<'a>>,
    spacecraft_names: &'a [String],
}

/// A spacecraft's totals of a run, its keys sorted.
#[derive(Serialize)]
struct SimulatedRow<'a> {
    fuel_final: f64,
    fuel_initial: f64,
    fuel_used: f64,
    name: &'a str,
    ran_dry_at: Option<f64>,
}

/// The samples of a run, each serialised when it is written.
struct Samples<'a>(&'a [Sample]);

/// One sample, its keys sorted.
#[derive(Serialize)]
struct SampleRow<'a> {
    angle_turned: f64,
    phase: &'static str,
    rotation_point: [f64; 3],
    rotation_point_velocity: [f64; 3],
    spacecraft: Craft<'a>,
    t: f64,
}

/// The spacecraft of one sample.
struct Craft<'a>(&'a [SampleSpacecraft]);

/// One spacecraft of one sample, its keys sorted.
#[derive(Serialize)]
struct CraftRow {
    dry: bool,
    fuel: f64,
    position: [f64; 3],
    thrust: [f64; 3],
    velocity: [f64; 3],
}

fn arr(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Serialize for Samples<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|x| SampleRow {
            angle_turned: x.angle_turned,
            phase: x.phase.label(),
            rotation_point: arr(&x.rotation_point),
            rotation_point_velocity: arr(&x.rotation_point_velocity),
            spacecraft: Craft(&x.spacecraft),
            t: x.t,
        }))
    }
}

impl Serialize for Craft<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|c| CraftRow {
            dry: c.dry,
            fuel: c.fuel,
            position: arr(&c.position),
            thrust: arr(&c.thrust),
            velocity: arr(&c.velocity),
        }))
    }
}

/// A JSON-ready summary of a rotation plan (the keys `pivot plan --json` promises).
#[derive(Clone, Debug, Serialize)]
pub struct RotationReport {
    pub rotation_point: [f64; 3],
    pub rotation_point_final: [f64; 3],
    pub centre_of_inverse_fuel_mass: [f64; 3],
    pub limiting_spacecraft: String,
    pub axis: [f64; 3],
    pub angle_deg: f64,
    pub duration: f64,
    pub pulse_fraction: f64,
    pub root_case: u8,
    pub pulse_width: f64,
    pub angular_acceleration: f64,
    pub tf_min: f64,
    pub tf_min_recursion: f64,
    pub tf4: f64,
    pub k: f64,
    pub cost: f64,
    pub fuel_used_total: f64,
    pub spacecraft: Vec<SpacecraftReport>,
    pub ran_dry: Vec<DryEvent>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SpacecraftReport {
    pub name: String,
    pub distance_to_axis: f64,
    pub fuel_initial: f64,
    pub fuel_used: f64,
    pub fuel_final: f64,
}

impl RotationReport {
    /// The report of `plan`, whose spacecraft are called `names`.
    pub fn of(plan: &RotationPlan, names: &[String]) -> RotationReport {
        let this = plan;
        let arr = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        RotationReport {
            rotation_point: arr(&this.rotation_point),
            rotation_point_final: arr(&this.rotation_point_final),
            centre_of_inverse_fuel_mass: arr(&this.centre_of_inverse_fuel_mass),
            limiting_spacecraft: names[this.limiting_spacecraft].clone(),
            axis: arr(&this.rotation.axis),
            angle_deg: this.rotation.angle.to_degrees(),
            duration: this.profile.duration,
            pulse_fraction: this.profile.pulse_fraction(),
            root_case: this.root_case.number(),
            pulse_width: this.profile.pulse_width,
            angular_acceleration: this.profile.angular_acceleration,
            tf_min: this.tf_min,
            tf_min_recursion: this.tf_min_recursion,
            tf4: this.tf4,
            k: this.k,
            cost: this.cost,
            fuel_used_total: this.fuel_used.iter().sum(),
            spacecraft: (0..names.len())
                .map(|i| SpacecraftReport {
                    name: names[i].clone(),
                    distance_to_axis: this.distances[i],
                    fuel_initial: this.fuel_initial[i],
                    fuel_used: this.fuel_used[i],
                    fuel_final: this.fuel_final[i],
                })
                .collect(),
            ran_dry: this.dry.clone(),
        }
    }
}
