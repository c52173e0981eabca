//! `Model::evaluate` performs no heap allocation: every NESC model evaluated many times with
//! changing inputs (so that table look-ups move between intervals) under a counting global
//! allocator.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use windaxis_daveml::Model;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// Counts per thread, so the test harness's other threads cannot disturb a count.
struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn evaluate_does_not_allocate() {
    let probe = allocations();
    drop(std::hint::black_box(Vec::<u8>::with_capacity(8)));
    assert_eq!(allocations() - probe, 1, "the counter counts");
    let Some(dir) = common::nesc_dir() else {
        return;
    };
    let files = common::dml_files(&dir.join("models"));
    assert!(files.len() >= 15, "only {} .dml files", files.len());
    for f in files {
        let m = Model::from_file(&f).unwrap_or_else(|e| panic!("{e}"));
        let inputs: Vec<(usize, f64)> = m
            .inputs()
            .filter(|(_, v)| v.is_input)
            .map(|(s, v)| (s, v.initial_value.unwrap_or(0.0)))
            .collect();
        let mut ws = m.workspace();
        m.evaluate(&mut ws).unwrap_or_else(|e| panic!("{e}"));
        let mut ok = 0;
        for k in 0..500 {
            // Inputs swept over ±30 around their initial values (the F-16's α over its
            // −10…45° breakpoints and beyond, and so on), differently for each input.
            for (j, &(s, v0)) in inputs.iter().enumerate() {
                let phase = (k * (j + 3)) % 61;
                ws.set(s, v0 + f64::from(phase as u32) - 30.0);
            }
            let before = allocations();
            let r = m.evaluate(&mut ws);
            let during = allocations() - before;
            // An error names the file and variable (it allocates its message, once, outside
            // the loop a simulator runs); only successful evaluations are counted.
            if r.is_ok() {
                ok += 1;
                assert_eq!(during, 0, "{}: evaluation {k} allocated", f.display());
            } else {
                m.reset(&mut ws);
            }
        }
        assert!(
            ok >= 250,
            "{}: only {ok} of 500 evaluations succeeded",
            f.display()
        );
    }
}
