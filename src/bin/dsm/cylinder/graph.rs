//! The disconnectivity graph of a cylinder database, `DIR/graph.png`
//! (survey, connect and escape redraw it).

use std::path::Path;

use dsm::landscape::disconnectivity::{build, GraphOptions};
use dsm::landscape::Database;
use dsm::scenes::cylinder::Cylinder;
use dsm::Result;

use crate::disconnectivity::{draw, GraphStyle};

/// Draws the database's disconnectivity graph into `DIR/graph.png` (nothing
/// without transition states).
pub(super) fn draw_graph(cyl: &Cylinder, db: &Database, out: &Path) -> Result<()> {
    if !db.transition_states().is_empty() {
        let g = build(
            db,
            &GraphOptions {
                include_isolated: true,
                ..Default::default()
            },
        )?;
        let style = GraphStyle::from_database(
            db,
            format!(
                "A0 = {}, lambda = {}, R0/t = {}",
                cyl.scene.aspect, cyl.scene.lambda, cyl.scene.rt
            ),
        );
        draw(&out.join("graph.png"), &g, &style)?;
    }
    Ok(())
}
