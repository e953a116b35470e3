//! No safe public function reaches out-of-bounds raw access: a layout can only be made by its
//! checked constructors, and the raw kernel refuses buffers shorter than the layout (a panic,
//! never a read past the end).

use solver::fluid::stream_collide::stream_collide;
use solver::fluid::{Bgk, Layout};

#[test]
fn a_layout_whose_buffer_would_overflow_is_refused_not_wrapped() {
    // (nx + 2)(ny + 2) wraps around in release builds without the checked arithmetic.
    for (nx, ny) in [(usize::MAX - 1, 1), (1 << 40, 1 << 40), (usize::MAX / 9, 1)] {
        let r = std::panic::catch_unwind(|| Layout::new(nx, ny));
        let message = *r.expect_err("an overflowing layout must be refused").downcast::<String>().unwrap();
        assert!(message.contains("does not fit in memory"), "{message}");
    }
    let l = Layout::new(30, 20);
    assert_eq!((l.nx(), l.ny(), l.sx()), (30, 20, 32));
    assert!(l.plane() >= 32 * 22 && l.len() == 9 * l.plane());
}

#[test]
fn a_chosen_plane_shorter_than_the_nodes_is_refused() {
    assert_eq!(Layout::with_plane(30, 20, 32 * 22 - 1), None);
    let l = Layout::with_plane(30, 20, 32 * 22 + 5).unwrap();
    assert_eq!((l.plane(), l.len()), (32 * 22 + 5, 9 * (32 * 22 + 5)));
    assert_eq!(Layout::with_plane(30, 20, usize::MAX / 4), None);
}

#[test]
fn the_kernel_refuses_buffers_shorter_than_its_layout() {
    let small = Layout::new(8, 8);
    let big = Layout::new(64, 64);
    let src = vec![0.0f64; small.len()];
    let mut dst = vec![0.0f64; small.len()];
    let op: solver::fluid::CollisionOperator<f64> = Bgk::new(0.8).into();
    let r = std::panic::catch_unwind(move || stream_collide(&src, &mut dst, &big, &op, None));
    let message = *r.expect_err("short buffers must be refused").downcast::<&str>().unwrap();
    assert!(message.contains("shorter than the layout"), "{message}");
}
