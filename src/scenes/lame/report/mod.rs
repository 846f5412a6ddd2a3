//! CSV text of `dsm lame` runs: the relaxed pattern's `wrinkles.csv`,
//! `m_of_r.csv` and `summary.csv` ([`relaxed`]), the `--buckling` row
//! ([`buckling`]) and the composed Table 4.4 relaxations ([`table`]). Each
//! builder returns the text (rows end in `\n`); the caller writes it.
//! Lengths are in the scene's units.

pub mod buckling;
pub mod relaxed;
pub mod table;

pub use buckling::{buckling_row, BUCKLING_HEADER};
pub use relaxed::{
    l_par_summary, m_of_r_csv, median, summary_csv, summary_fields, wrinkles_csv, LparSummary,
    RelaxedRun, M_OF_R_HEADER, WRINKLES_HEADER,
};
pub use table::{
    fitted_prefactor, parse_summary, parse_time, prefactor_of, read_runs, table_csv, RunFilter,
    TableRun, SUMMARY_COLUMNS,
};
