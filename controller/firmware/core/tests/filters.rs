//! The hardware filters built from the identifier plan pass exactly the
//! frames a leg's node acts on.

use controller::node::{Node, NodeSettings};
use firmware_core::filter::Filters;
use protocol::id::{unpack, Addressing};
use protocol::PLANT;

#[test]
fn filters_pass_what_the_node_accepts_from_the_plant_and_nothing_else() {
    for leg in 1..=6u8 {
        let node = Node::<4>::new(leg, NodeSettings::default());
        let filters = Filters::for_legs(&[leg]).unwrap();
        for id in 0..=0x7FFu16 {
            // What the node would act on: its own acceptance (node field
            // plant or leg) of a frame the plant sends.
            let from_plant = unpack(id).is_ok_and(|(f, n)| match f.addressing() {
                Addressing::Broadcast | Addressing::ToLeg => true,
                Addressing::FromAny => n == PLANT,
                Addressing::FromLeg => false,
            });
            let acts = node.accepts(id) && from_plant;
            assert_eq!(filters.passes(id), acts, "leg {leg}, id {id:#05x}");
        }
    }
}

#[test]
fn a_controller_of_several_legs_passes_the_union() {
    let all = Filters::for_legs(&[1, 2, 3, 4, 5, 6]).unwrap();
    for id in 0..=0x7FFu16 {
        let any = (1..=6).any(|l| Filters::for_legs(&[l]).unwrap().passes(id));
        assert_eq!(all.passes(id), any, "id {id:#05x}");
    }
}
