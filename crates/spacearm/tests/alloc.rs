//! The integration loop allocates nothing per step or per sample.
//!
//! A counting global allocator (this test binary only) counts heap allocations during whole
//! simulations, on the test's own thread (the test harness's threads allocate at times of their
//! own, which made a process-wide count flaky). Allocations made once per run or per event-free piece (output buffers, the
//! integrator's set-up) do not grow with the simulated time; anything per step or per sample
//! would. So two runs that differ only in duration (same pieces, same output rate, about 4× the
//! steps and samples) must allocate exactly as often.

// The only unsafe code of the project: a GlobalAlloc that forwards to the system allocator.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use spacearm::{LoadPulse, Model, Output, PulseShape, SimOptions, simulate_with};

struct Counting;

thread_local! {
    /// Allocations made by this thread (const-initialized: reading it allocates nothing).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: a thread being torn down may still free and allocate
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(model: &Model, output: &Output) -> (usize, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    let sim = simulate_with(
        model,
        &SimOptions {
            output: output.clone(),
        },
        &mut |_| true,
    )
    .unwrap();
    let count = ALLOCATIONS.with(Cell::get) - before;
    (count, sim.stats.accepted_steps)
}

#[test]
fn allocations_do_not_grow_with_steps_or_samples() {
    let case = |duration: f64| {
        Model::builder(duration, 1000.0)
            .initial_rates(&[2.0, 2.0])
            .rotation(spacearm::BaseRotation {
                rate_amplitude: 0.5,
                frequency: 1.0,
                phase: 0.0,
            })
            .load(LoadPulse {
                start: 0.0,
                duration: 0.2,
                force: [0.0, 100.0],
                moment: 0.0,
                shape: PulseShape::Rectangle,
            })
            .build()
            .unwrap()
    };
    let some =
        Output::Columns(spacearm::columns::Selection::parse(2, &["ender", "tau_spring1"]).unwrap());
    for output in [Output::Ender, Output::Full, some] {
        let (short, steps_short) = allocations(&case(2.0), &output);
        let (long, steps_long) = allocations(&case(8.0), &output);
        assert!(
            steps_long > 3 * steps_short,
            "{steps_short} vs {steps_long} steps"
        );
        assert_eq!(
            short, long,
            "{output:?}: {short} allocations for {steps_short} steps, {long} for {steps_long}"
        );
    }
}

/// The free base's pipeline ([`spacearm::free_base::forward`]) and its event handling.
#[test]
fn a_free_base_allocates_nothing_per_step_or_sample() {
    let case = |duration: f64| {
        let text = format!(
            "duration = {duration}\noutput_rate = 1000.0\n[initial]\nrates = [2.0, 2.0]\n\
             [base]\nfree = true\nmass = 20.0\ninertia = 0.5\nmount = [0.2, 0.0]\n\
             [base.attitude]\nkp = 10.0\nkd = 2.0\n\
             [[base.load]]\nstart = 0.1\nduration = 0.3\nforce = [1.0, 2.0]\nmoment = 0.1\n\
             [[base.disturbance]]\nchannel = \"torque\"\nspectrum = \"band\"\nhigh = 5.0\nrms = 0.2\nseed = 1\n\
             [[load]]\nstart = 0.0\nduration = 0.2\nforce = [0.0, 100.0]\n"
        );
        spacearm::scenario::load_str(&text, "free.toml").unwrap()
    };
    for output in [Output::Ender, Output::Full] {
        let (short, steps_short) = allocations(&case(2.0), &output);
        let (long, steps_long) = allocations(&case(8.0), &output);
        assert!(
            steps_long > 3 * steps_short,
            "{steps_short} vs {steps_long} steps"
        );
        assert_eq!(
            short, long,
            "{output:?}: {short} allocations for {steps_short} steps, {long} for {steps_long}"
        );
    }
}
