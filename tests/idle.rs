//! The editor at rest does not grow its memory: frames with no input, after a warm-up, leave
//! the live heap where it was (a counting global allocator, this test binary only).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

use eframe::egui;
use primos::app::{Action, PrimosApp, State};

struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(
            new_size as isize - layout.size() as isize,
            Ordering::Relaxed,
        );
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn frame(ctx: &egui::Context, app: &mut PrimosApp, t: f64) {
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1400.0, 860.0),
        )),
        time: Some(t),
        ..Default::default()
    };
    let mut out = ctx.run_ui(input, |ui| app.show(ui));
    out.textures_delta.clear(); // no GPU here to upload the font atlas to
    std::hint::black_box(ctx.tessellate(out.shapes, out.pixels_per_point));
}

#[test]
fn idle_frames_do_not_grow_the_heap() {
    let ctx = egui::Context::default();
    let mut app = PrimosApp::new(State::default()).unwrap();
    app.apply(Action::DrawSamples {
        count: 20,
        seed: Some(3),
    });
    let mut t = 0.0;
    let mut run = |n: usize, app: &mut PrimosApp| {
        for _ in 0..n {
            t += 1.0 / 60.0;
            frame(&ctx, app, t);
        }
        LIVE.load(Ordering::Relaxed)
    };
    run(60, &mut app); // warm-up: fonts, caches, plot memories
    let a = run(200, &mut app);
    let b = run(200, &mut app);
    let c = run(200, &mut app);
    // the same live heap, to within a few kilobytes of bookkeeping, however long it idles
    let growth = [(b - a), (c - b)];
    eprintln!("live heap after warm-up {a} bytes; growth per 200 idle frames {growth:?}");
    assert!(
        growth.iter().all(|g| g.abs() < 16 * 1024),
        "live heap grew by {growth:?} bytes over 200 idle frames"
    );
}
