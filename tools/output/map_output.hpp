// clunk map's output, shared with clunk paper: the JSON, the text table and the files of an excitation map.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "clunk/maps/excitation_map.hpp"
#include "clunk/sweeps/sweep.hpp"
#include "io/output_dir.hpp"

namespace clunk::cli {

/// The map's provenance block (the scene, the simulation options, the thread count).
nlohmann::json map_provenance(const Scene& sc, const MapOptions& o);
/// One case of map_json's "cases": its grid point, Q1, its impacts and their metrics.
nlohmann::json map_case_json(const MapCase& c);
/// The whole result as JSON (map.json).
nlohmann::json map_json(const Scene& sc, const MapResult& r, const MapOptions& o);
/// json_text(map_json(sc, r, o), 2) and a line break, byte for byte, written case by case (clunk map
/// --json): the memory it holds is one case's, not the whole tree's and its text.
void write_map_json(std::ostream& out, const Scene& sc, const MapResult& r, const MapOptions& o);
/// The text report: Q1 over the grid, Table 4 and the deviations.
/// Q1 over the grid and Table 4 at each point as Markdown tables, to the paper's two decimals; with
/// `paper_table4` (point -> the nine values as the paper prints them, in the order Q5/Q4, Q6/Q4, Q6/Q5,
/// Q7/Q4, Q7/Q5, Q7/Q6, Q7*/Q4, Q7*/Q5, Q7*/Q6) a column of the paper's values beside clunk's.
std::string map_markdown(const MapResult& r, const std::map<std::string, std::vector<std::string>>* paper_table4);
std::string map_text(const Scene& sc, const MapResult& r, const MapOptions& o);
/// map.json, q1.csv, metrics.csv, deviations.csv and Figs. 9-10 (gnuplot run when `plots`).
/// The map's tables: q1 (one row per case), metrics (one row per labelled impact), deviations (Table 4).
struct MapTables {
  SweepTable q1, metrics, deviations;
};
MapTables map_tables(const MapResult& r);
/// map.json, the tables (q1.csv, metrics.csv, deviations.csv; or map.h5 with one group per table and the
/// provenance as root attributes when `hdf5`), and Figs. 9-10 with their data.
void add_map_outputs(OutputDir& out, const Scene& sc, const MapResult& r, const MapOptions& o, bool plots, bool hdf5 = false);

}  // namespace clunk::cli
