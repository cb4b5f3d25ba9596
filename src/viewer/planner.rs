//! Re-planning off the UI thread: the window sends the edited scene, a worker plans it (and
//! builds the time line and the renderer's statics) and sends the result back. Requests that pile
//! up while one is planned are collapsed to the newest.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

use crate::render::SceneStatics;
use crate::scene::{Scene, SceneError};
use crate::sim::campaign::Strategy;
use crate::sim::plan::ManeuverPlan;
use crate::sim::snapshot::Timeline;

/// A scene planned, ready to be shown.
pub(crate) struct Planned {
    /// A campaign's turning retargets as one sequence (`CampaignTimeline::plan`).
    pub plan: ManeuverPlan,
    /// The strategy flown, for a campaign scene.
    pub strategy: Option<Strategy>,
    pub timeline: Arc<dyn Timeline>,
    pub statics: Arc<SceneStatics>,
    /// Fuel each spacecraft burns over the whole plan (kg): the fuel table's end column, found
    /// once rather than each frame (10^6 sums for a swarm).
    pub fuel_used: Vec<f64>,
    /// The fuel table's rows: every spacecraft up to [`FUEL_TABLE_ROWS`], else the ones with
    /// the least fuel at the end, least first (of a swarm, those a user looks for).
    pub table_rows: Vec<usize>,
    pub elapsed: Duration,
}

/// Rows of the fuel table.
pub(crate) const FUEL_TABLE_ROWS: usize = 12;

/// [`Planned::table_rows`]: `0..n` for a short list; else the `FUEL_TABLE_ROWS` spacecraft whose
/// fuel at the end (`fuel - used`) is least, least first, ties by index.
fn table_rows(plan: &ManeuverPlan, used: &[f64]) -> Vec<usize> {
    let n = plan.spacecraft.len();
    if n <= FUEL_TABLE_ROWS {
        return (0..n).collect();
    }
    let end = |i: usize| plan.spacecraft[i].fuel - used[i];
    let order = |a: &usize, b: &usize| end(*a).total_cmp(&end(*b)).then(a.cmp(b));
    let mut rows: Vec<usize> = (0..n).collect();
    rows.select_nth_unstable_by(FUEL_TABLE_ROWS - 1, order);
    rows.truncate(FUEL_TABLE_ROWS);
    rows.sort_unstable_by(order);
    rows
}

/// Plans `scene`; the error is the scene's message (it names t_f,min when the duration is too
/// short).
pub(crate) fn plan_scene(
    scene: &Scene,
    closed_loop: bool,
    strategy: Option<Strategy>,
) -> Result<Planned, SceneError> {
    let start = Instant::now();
    let (plan, timeline): (ManeuverPlan, Arc<dyn Timeline>) = match strategy {
        Some(s) if scene.campaign.is_some() => {
            let tl = scene.campaign_timeline(s, &|| {})?;
            if tl.plan().rotations.is_empty() {
                return Err(SceneError::new(
                    &scene.file,
                    "campaign",
                    format!(
                        "{s}: no retarget turns before a tank reaches its reserve; allowed: a campaign with one retarget at least"
                    ),
                ));
            }
            (tl.plan().clone(), Arc::new(tl))
        }
        _ => {
            if closed_loop {
                scene.check_kept_samples()?;
            }
            let plan = scene.plan(&mut |_| {})?;
            let timeline = Arc::from(scene.timeline(plan.clone(), closed_loop));
            (plan, timeline)
        }
    };
    let statics = Arc::new(SceneStatics::new(timeline.as_ref()));
    let fuel_used = plan.cumulative_fuel_used();
    Ok(Planned {
        table_rows: table_rows(&plan, &fuel_used),
        fuel_used,
        plan,
        strategy: strategy.filter(|_| scene.campaign.is_some()),
        timeline,
        statics,
        elapsed: start.elapsed(),
    })
}

/// What the worker plans: the edited scene and, for a campaign, the strategy to fly.
pub(crate) type Job = (Scene, Option<Strategy>);

/// The answer to request `generation`.
pub(crate) struct Answer {
    pub generation: u64,
    pub result: Result<Planned, SceneError>,
}

/// The worker and its channels.
pub(crate) struct Planner {
    tx: Option<Sender<(u64, Job)>>,
    rx: Receiver<Answer>,
    worker: Option<std::thread::JoinHandle<()>>,
    /// Newest generation asked for and newest answered.
    pub requested: u64,
    pub answered: u64,
}

impl Planner {
    pub fn new(closed_loop: bool) -> Self {
        let (tx, worker_rx) = channel::<(u64, Job)>();
        let (worker_tx, rx) = channel::<Answer>();
        let worker = std::thread::Builder::new()
            .name("pivot-view-planner".into())
            .spawn(move || {
                while let Ok(mut job) = worker_rx.recv() {
                    // Only the newest request matters.
                    while let Ok(newer) = worker_rx.try_recv() {
                        job = newer;
                    }
                    let (generation, (scene, strategy)) = job;
                    let result = plan_scene(&scene, closed_loop, strategy);
                    if worker_tx.send(Answer { generation, result }).is_err() {
                        break;
                    }
                }
            })
            .ok();
        Self {
            tx: Some(tx),
            rx,
            worker,
            requested: 0,
            answered: 0,
        }
    }

    /// Asks for `scene` to be planned (a campaign's for `strategy`).
    pub fn request(&mut self, scene: Scene, strategy: Option<Strategy>) {
        self.requested += 1;
        if let Some(tx) = &self.tx {
            let _ = tx.send((self.requested, (scene, strategy)));
        }
    }

    /// True while an answer to the newest request is awaited.
    pub fn busy(&self) -> bool {
        self.answered < self.requested
    }

    /// The newest answer that arrived, if any.
    pub fn poll(&mut self) -> Option<Answer> {
        let mut last = None;
        while let Ok(a) = self.rx.try_recv() {
            last = Some(a);
        }
        self.take(last)
    }

    /// Waits (at most `timeout`) for the answer to the newest request.
    pub fn wait(&mut self, timeout: Duration) -> Option<Answer> {
        let end = Instant::now() + timeout;
        let mut last = None;
        while self.busy() {
            let left = end.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(a) => {
                    self.answered = self.answered.max(a.generation);
                    last = Some(a);
                }
                Err(_) => break,
            }
        }
        self.take(last)
    }

    fn take(&mut self, a: Option<Answer>) -> Option<Answer> {
        let a = a?;
        self.answered = self.answered.max(a.generation);
        Some(a)
    }
}

impl Drop for Planner {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A swarm's table lists the 12 with the least fuel at the end, least first; nobody left out
    /// has less than the last row; a short list is every spacecraft in order.
    #[test]
    fn a_long_fuel_table_lists_the_least_fuel_at_the_end() {
        let text =
            include_str!("../../scenes/swarm-10000.toml").replace("count = 10000", "count = 500");
        let scene = Scene::parse(&text, "swarm-500.toml").unwrap();
        let plan = scene.plan(&mut |_| {}).unwrap();
        let used = plan.cumulative_fuel_used();
        let rows = table_rows(&plan, &used);
        let end = |i: usize| plan.spacecraft[i].fuel - used[i];
        assert_eq!(rows.len(), FUEL_TABLE_ROWS);
        assert!(rows.windows(2).all(|w| end(w[0]) <= end(w[1])));
        let last = end(rows[FUEL_TABLE_ROWS - 1]);
        assert!(
            (0..500)
                .filter(|i| !rows.contains(i))
                .all(|i| end(i) >= last)
        );
        assert!(end(rows[0]) < end(rows[FUEL_TABLE_ROWS - 1]));
        let short = Scene::parse(crate::scene::DEFAULT_SCENE, "default.toml").unwrap();
        let plan = short.plan(&mut |_| {}).unwrap();
        let rows = table_rows(&plan, &plan.cumulative_fuel_used());
        assert_eq!(rows, (0..plan.spacecraft.len()).collect::<Vec<_>>());
    }
}
