// Printing for fdmctl calib: lengths and flows in the unit the user chose, and the JSON forms of
// the calibration records (always millimetres, with the unit in every key).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/records.h"
#include "fdm/calibdb/residuals.h"
#include "fdm/calibdb/thickness_steps.h"
#include "fdm/common/json_writer.h"
#include "fdm/common/units.h"
#include "fdm/slicer/flow_model.h"

namespace fdm::cli {

// "0.0050in" / "0.1270mm"; `decimals` past the unit's usual four when asked.
std::string Len(Length length, LengthUnit unit, int extra_decimals = 0);
// "in3/s" or "mm3/s": the flow unit shown with `unit`'s lengths.
std::string FlowUnit(LengthUnit unit);
// "1.234mm3/s" or "7.53e-05in3/s".
std::string Flow(double flow_mm3_per_s, LengthUnit unit);

// An audit entry's details (a JSON object in millimetres) as "key value" pairs in `unit`: keys
// ending in _mm are lengths, _mm3_per_s flows, _mm_per_s speeds, _c temperatures; the unit
// suffix is dropped from the key and written after the value. Text that is not a JSON object is
// returned as it is.
std::string FormatAuditDetails(std::string_view details_json, LengthUnit unit);

// Text blocks.
std::string FormatProfile(const calibdb::Profile& p, LengthUnit unit);
std::string FormatRun(const calibdb::CalibrationRun& r);
std::string FormatPlan(const calibdb::CalibrationBlockPlan& plan, const slicer::FlowModel* model,
                       LengthUnit unit);
std::string FormatMeasurements(const std::vector<calibdb::Measurement>& ms, LengthUnit unit);
std::string FormatFit(const calibdb::FitRecord& fit, LengthUnit unit);
// The machines, materials and nozzles profiles can be made of.
std::string FormatReference(const std::vector<calibdb::Machine>& machines,
                            const std::vector<calibdb::Material>& materials,
                            const std::vector<calibdb::Nozzle>& nozzles, LengthUnit unit);
std::string FormatSteps(const std::vector<calibdb::ThicknessStep>& steps, LengthUnit unit);
// Each measurement's residual, flagged outliers named; `left_out` are marked as left out.
std::string FormatResiduals(const calibdb::ResidualReport& r, const std::vector<int64_t>& left_out,
                            LengthUnit unit);

// An SVG of `fit`'s curves (width against flow, each over its valid range) with the measured
// points and flagged outliers of `residuals`, axes labelled in `unit` (calib_plot.cc).
std::string FlowCurvesSvg(const calibdb::FitRecord& fit, const calibdb::ResidualReport& residuals,
                          LengthUnit unit);

// JSON members and values.
void WriteProfileJson(JsonWriter& w, const calibdb::Profile& p);
void WriteRunJson(JsonWriter& w, const calibdb::CalibrationRun& r);
void WritePlanJson(JsonWriter& w, const calibdb::CalibrationBlockPlan& plan,
                   const slicer::FlowModel* model);
void WriteMeasurementJson(JsonWriter& w, const calibdb::Measurement& m);
void WriteMachineJson(JsonWriter& w, const calibdb::Machine& m);
void WriteMaterialJson(JsonWriter& w, const calibdb::Material& m);
void WriteNozzleJson(JsonWriter& w, const calibdb::Nozzle& n);
void WriteFitJson(JsonWriter& w, const calibdb::FitRecord& fit);
void WriteStepsJson(JsonWriter& w, const std::vector<calibdb::ThicknessStep>& steps);
void WriteResidualsJson(JsonWriter& w, const calibdb::ResidualReport& r,
                        const std::vector<int64_t>& left_out);

}  // namespace fdm::cli
