//! Proof that the controller links with no `std` on a Cortex-M4F: one leg
//! controller ticking forever on inputs the optimiser cannot see through.
#![no_std]
#![no_main]

use controller::{LegConfig, LegController, Sample};
use core::hint::black_box;
use cortex_m_rt::entry;

#[entry]
fn main() -> ! {
    let cfg = black_box(LegConfig::paper_default(1, 6));
    let mut ctl = match LegController::<4>::new(cfg) {
        Ok(c) => c,
        Err(e) => {
            black_box(e);
            #[allow(clippy::empty_loop)]
            loop {}
        }
    };
    ctl.start();
    let mut tick: u32 = 0;
    loop {
        let sample = Sample {
            tick: black_box(tick),
            theta: black_box([0.1, -0.5]),
            foot_force: black_box([0.0, 150.0]),
        };
        let out = ctl.tick(black_box(tick), black_box(Some(&sample)));
        black_box(out);
        tick = tick.wrapping_add(1);
    }
}

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    #[allow(clippy::empty_loop)]
    loop {}
}
