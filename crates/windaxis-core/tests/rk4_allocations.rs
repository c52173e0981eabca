//! The RK4 step performs zero heap allocations: a counting global allocator around many steps
//! of the full aircraft path (Earth model, atmosphere, wind, load model, α̇/β̇ handling), and
//! around a load model wrapped in a compiled feedback block diagram that reads Euler angles,
//! rates, β̇ and the load factor through every block kind.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::{UnitQuaternion, Vector3};
use windaxis_core::atmosphere::UsStandard1976;
use windaxis_core::dynamics::Dynamics;
use windaxis_core::earth::FlatEarth;
use windaxis_core::feedback::{Block, BlockDiagram, BlockKind, Controlled, Input, Signal};
use windaxis_core::integrate::rk4_step;
use windaxis_core::mass::{InertiaComponents, MassProperties};
use windaxis_core::simple_loads::LinearDamping;
use windaxis_core::state::{RigidBodyState, StateVector};
use windaxis_core::vehicle::{AircraftDynamics, ConstantControls, Environment};
use windaxis_core::wind::WindField;

struct Counting;
thread_local! {
    // Per thread, so the test harness's own threads cannot disturb the count.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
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

fn damping() -> LinearDamping {
    let mass = MassProperties::new(
        1000.0,
        InertiaComponents {
            ixx_kg_m2: 1000.0,
            iyy_kg_m2: 2000.0,
            izz_kg_m2: 2800.0,
            ixz_kg_m2: 50.0,
            ..Default::default()
        },
    )
    .unwrap();
    LinearDamping {
        mass,
        thrust_n: 2000.0,
        velocity_damping_per_s: 0.05,
        rate_damping_per_s: 1.0,
    }
}

fn environment() -> Environment<FlatEarth, UsStandard1976> {
    Environment {
        earth: FlatEarth::default(),
        atmosphere: UsStandard1976,
        wind: WindField::Steady {
            velocity_ned_mps: Vector3::new(3.0, -2.0, 0.0),
        },
    }
}

fn initial_state<const N: usize>() -> StateVector<N> {
    RigidBodyState {
        position_m: Vector3::new(0.0, 0.0, -1500.0),
        velocity_mps: Vector3::new(50.0, 1.0, 2.0),
        attitude: *UnitQuaternion::from_euler_angles(0.1, 0.05, 1.0).quaternion(),
        angular_rate_rps: Vector3::new(0.1, -0.05, 0.2),
    }
    .to_vector::<N>()
}

/// 2 000 RK4 steps from `x` with no heap allocation (the counter itself is checked first:
/// one deliberate allocation is seen); returns the final state.
fn steps_without_allocating<D: Dynamics<N>, const N: usize>(
    d: &D,
    mut x: StateVector<N>,
) -> StateVector<N> {
    let mut record = d.new_record();
    let mut scratch = d.new_record();
    let probe_before = allocations();
    drop(std::hint::black_box(Vec::<u8>::with_capacity(16)));
    assert_eq!(allocations() - probe_before, 1);
    let before = allocations();
    for i in 0..2_000u64 {
        x = rk4_step(d, i as f64 * 0.01, 0.01, &x, &mut record, &mut scratch).unwrap();
    }
    let after = allocations();
    assert_eq!(after - before, 0, "heap allocations during 2 000 RK4 steps");
    assert!(x.iter().all(|v| v.is_finite()));
    x
}

#[test]
fn rk4_step_does_not_allocate() {
    let d = AircraftDynamics::new(environment(), damping(), ConstantControls(()));
    steps_without_allocating(&d, initial_state::<13>());
}

#[test]
fn rk4_step_with_a_block_diagram_does_not_allocate() {
    let one = |input: Input| vec![(input, 1.0)];
    let law = BlockDiagram::compile(&[
        Block {
            kind: BlockKind::Washout {
                time_constant_s: 2.0,
            },
            inputs: one(Input::Signal(Signal::R)),
            channel: None,
        },
        Block {
            kind: BlockKind::Lag {
                gain: 0.5,
                time_constant_s: 0.2,
            },
            inputs: one(Input::Signal(Signal::LoadFactor)),
            channel: None,
        },
        Block {
            kind: BlockKind::Integrator { gain: 0.1 },
            inputs: one(Input::Signal(Signal::Roll)),
            channel: None,
        },
        Block {
            kind: BlockKind::RateLimit {
                rate_max_per_s: 1.0,
                time_constant_s: 0.05,
            },
            inputs: one(Input::Signal(Signal::BetaDot)),
            channel: None,
        },
        Block {
            kind: BlockKind::Sum,
            inputs: vec![
                (Input::Block(0), 1.0),
                (Input::Block(1), -1.0),
                (Input::Block(2), 2.0),
                (Input::Block(3), 1.0),
            ],
            channel: None,
        },
        Block {
            kind: BlockKind::Saturation {
                min: -0.2,
                max: 0.2,
            },
            inputs: one(Input::Block(4)),
            channel: Some(0),
        },
    ])
    .unwrap();
    let loads = damping();
    // The damping model has no controls: the law's command goes nowhere, but every block runs.
    let vehicle = Controlled::new(loads, law, 0, |_: &mut (), _, _| {}, &[false]).unwrap();
    let d = AircraftDynamics::new(environment(), vehicle, ConstantControls(()));
    let x = steps_without_allocating(&d, initial_state::<17>());
    // The law's states moved (the integrator of φ is not at zero), so every block ran.
    assert!(x[15] != 0.0, "integrator state {}", x[15]);
}
