//! The engine over the CAN frame link on the in-memory bus: the same
//! replies as the node fed directly, the hardware filters from the plan,
//! overruns and a full transmit path counted.

mod common;

use controller::node::{Node, NodeSettings};
use embedded_can::nb::Can as _;
use firmware_core::can::{serve, CanLink, TickFrame};
use firmware_core::engine::Engine;
use firmware_core::filter::{FilterError, Filters};
use firmware_core::membus::{MemBus, MemCan};
use firmware_core::meter::NoMeter;
use firmware_core::tick::Lockstep;
use protocol::CanFrame;

/// Runs the bus until idle; after every frame the device's RX interrupt
/// runs, then its tick work (as on a board, where both are much faster
/// than one frame time).
fn settle(
    bus: &MemBus,
    engine: &mut Engine<NoMeter, 1>,
    link: &mut CanLink<MemCan>,
    ls: &mut Lockstep,
    t: &mut u32,
) {
    while bus.step().is_some() {
        *t += 100;
        link.on_rx_interrupt(*t);
        serve(engine, link, Some(&mut *ls), &mut || *t + 10);
    }
}

#[test]
fn one_leg_over_can_answers_as_the_node_itself() {
    let bus = MemBus::new();
    let mut plant = bus.attach(64, 64, 0);
    let mut link = CanLink::new(bus.attach(3, 3, 28), &[2]).unwrap();
    assert_eq!(
        link.controller().filters().unwrap(),
        Filters::for_legs(&[2]).unwrap().entries()
    );
    let mut engine = Engine::<NoMeter, 1>::new();
    engine.boot(&[2], NodeSettings::default()).unwrap();
    let mut reference = Node::<4>::new(2, NodeSettings::default());
    let mut ls = Lockstep::new(400);
    let mut t = 0u32;
    let mut want: Vec<CanFrame> = Vec::new();
    let mut got: Vec<CanFrame> = Vec::new();
    let send = |plant: &mut MemCan, f: &CanFrame| plant.transmit(f).unwrap();
    for f in common::config_frames(2) {
        send(&mut plant, &f);
        want.extend(reference.handle(&f));
    }
    settle(&bus, &mut engine, &mut link, &mut ls, &mut t);
    for k in 0..600 {
        // Another leg's traffic shares the bus: the filters keep it out.
        for f in [
            common::sync(k),
            common::sensor(1, k),
            common::sensor(2, k),
            common::sensor(3, k),
        ] {
            send(&mut plant, &f);
            want.extend(reference.handle(&f));
        }
        settle(&bus, &mut engine, &mut link, &mut ls, &mut t);
        while let Ok(f) = plant.receive() {
            got.push(f);
        }
    }
    while let Ok(f) = plant.receive() {
        got.push(f);
    }
    // Config ack arrives in the first settle; commands every tick after.
    got.sort_by_key(|f| f.raw_id());
    want.sort_by_key(|f| f.raw_id());
    assert_eq!(got.len(), want.len());
    assert_eq!(got, want);
    assert_eq!(engine.nodes()[0].counters().ticks, 600);
    let c = link.counters;
    assert_eq!(
        (
            c.refused,
            c.hw_overruns,
            c.rx_queue_full,
            c.tx_dropped,
            c.errors
        ),
        (0, 0, 0, 0, 0)
    );
    // Only the leg's own frames reached it: the Config frames and their
    // commit, then 2 a tick.
    assert_eq!(
        c.received,
        protocol::params::PARAM_COUNT as u32 + 1 + 2 * 600
    );
    assert_eq!((ls.stats.ticks, ls.stats.late), (600, 0));
}

#[test]
fn a_late_rx_interrupt_is_an_overrun_and_a_busy_bus_fills_the_backlog() {
    let bus = MemBus::new();
    let mut plant = bus.attach(64, 64, 0);
    let mut link = CanLink::new(bus.attach(3, 1, 28), &[1]).unwrap();
    for k in 0..5 {
        plant.transmit(&common::sync(k)).unwrap();
    }
    while bus.step().is_some() {}
    // Three fit the FIFO, two were lost; the interrupt reports it.
    assert_eq!(link.on_rx_interrupt(1), 3);
    assert_eq!(link.counters.hw_overruns, 1);
    // The last tick frame taken (tick 2), once.
    assert_eq!(
        link.take_tick_frame(),
        Some(TickFrame {
            at: 1,
            counter: protocol::seq::sync_counter(2)
        })
    );
    assert_eq!(link.take_tick_frame(), None);
    // One mailbox: the second reply waits in the backlog until the bus moves.
    link.send(common::sensor(1, 0));
    link.send(common::sensor(1, 1));
    assert_eq!(link.tx_backlog(), 1);
    bus.step();
    link.flush();
    assert_eq!(link.tx_backlog(), 0);
    assert_eq!(link.counters.sent, 2);
}

#[test]
fn too_few_filter_banks_is_an_error() {
    let bus = MemBus::new();
    let r = CanLink::new(bus.attach(3, 3, 4), &[1]);
    assert!(matches!(r, Err(FilterError::NoRoom { need: 5, have: 4 })));
}
