//! The steppers and the output evaluation allocate nothing per step.
//!
//! Only the allocations of the test's own thread are counted: the test harness's threads
//! allocate at times of their own (seen as 4 allocations during the loop on a loaded machine).

use nalgebra::DVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use vehicle_model::{PlantParams, Rk4, ZohDiscretization};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted (const-initialized: no allocation).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.try_with(Cell::get).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steps_do_not_allocate() {
    let plant = PlantParams::default().build().unwrap();
    let zoh = ZohDiscretization::new(&plant.a, &plant.b, 1e-3).unwrap();
    let mut rk = Rk4::new(&plant.a, &plant.b, 3e-4).unwrap();
    let n = plant.n_states();
    let mut x = DVector::zeros(n);
    let mut x2 = DVector::zeros(n);
    let mut s = DVector::zeros(n);
    let mut dx = DVector::zeros(n);
    let mut y = DVector::zeros(plant.n_outputs());
    let mut u = DVector::zeros(8);
    let before = ALLOCS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    for k in 0..200 {
        u[4] = 100.0 * (k as f64 * 0.01).sin();
        u[0] = 0.01;
        zoh.step(&mut x, &u, &mut s).unwrap();
        rk.step(&mut x2, &u, 1e-3).unwrap();
        plant.outputs(&x, &u, &mut y).unwrap();
        plant.derivatives(&x, &u, &mut dx).unwrap();
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "allocations during stepping");
    assert!(y.amax() > 0.0 && (&x - &x2).amax() < 1e-6 * x.amax());
}
