// CalibrationDb::Export and CalibrationDb::Import: one profile with everything recorded for it,
// out to an ExchangeDocument and back in, in one transaction.
#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "database_impl.h"
#include "fdm/calibdb/database.h"
#include "rows.h"
#include "validate.h"

namespace fdm::calibdb {
namespace {

using sql::Statement;
using sql::Transaction;

// The first difference between a record in a file and the stored one, or empty.
std::string Differs(const Machine& a, const Machine& b) {
  if (a.model != b.model) return "model";
  if (!Same(a.envelope_x.mm(), b.envelope_x.mm()) || !Same(a.envelope_y.mm(), b.envelope_y.mm()) ||
      !Same(a.envelope_z.mm(), b.envelope_z.mm())) {
    return "build envelope";
  }
  if (!Same(a.max_liquefier_c, b.max_liquefier_c)) return "maximum liquefier temperature";
  if (!Same(a.max_chamber_c, b.max_chamber_c)) return "maximum chamber temperature";
  return {};
}

std::string Differs(const Material& a, const Material& b) {
  return a.description != b.description ? "description" : "";
}

std::string Differs(const Nozzle& a, const Nozzle& b) {
  if (!Same(a.tip_diameter.mm(), b.tip_diameter.mm())) return "tip diameter";
  if (!Same(a.min_layer.mm(), b.min_layer.mm()) || !Same(a.max_layer.mm(), b.max_layer.mm())) {
    return "layer range";
  }
  if (!Same(a.min_road_width.mm(), b.min_road_width.mm()) ||
      !Same(a.max_road_width.mm(), b.max_road_width.mm())) {
    return "road width range";
  }
  return {};
}

std::string Differs(const ProfileSpec& a, const Profile& b) {
  if (a.machine != b.machine.name) return "machine";
  if (a.material != b.material.name) return "material";
  if (a.nozzle != b.nozzle.name) return "nozzle";
  if (!Same(a.liquefier_c, b.liquefier_c)) return "liquefier temperature";
  if (!Same(a.chamber_c, b.chamber_c)) return "chamber temperature";
  if (!Same(a.head_speed_mm_per_s, b.head_speed_mm_per_s)) return "head speed";
  if (a.style != b.style) return "build style";
  return {};
}

bool SameMeasurement(const Measurement& a, const Measurement& b) {
  return Same(a.thickness.mm(), b.thickness.mm()) && Same(a.flow_mm3_per_s, b.flow_mm3_per_s) &&
         Same(a.width.mm(), b.width.mm()) && a.measured_at == b.measured_at;
}

// One import, inside its transaction.
class Importer {
 public:
  Importer(CalibrationDb::Impl& im, const ExchangeDocument& doc, std::string_view actor)
      : im_(im), doc_(doc), actor_(actor) {}

  Status Run() {
    FDM_RETURN_IF_ERROR(Reference());
    FDM_RETURN_IF_ERROR(Runs());
    FDM_RETURN_IF_ERROR(Fits());
    JsonWriter d(false);
    d.BeginObject().Member("runs_added", sum_.runs_added).Member("runs_skipped", sum_.runs_skipped);
    d.Member("measurements_added", sum_.measurements_added);
    d.Member("withdrawals_added", sum_.withdrawals_added).Member("fits_added", sum_.fits_added);
    d.Member("fits_skipped", sum_.fits_skipped).EndObject();
    return im_.Audit(actor_, "import", "profiles", profile_.id, profile_.id, d.str());
  }
  const ImportSummary& summary() const { return sum_; }

 private:
  using Impl = CalibrationDb::Impl;

  // Machine, material, nozzle and profile, matched by name and added when missing.
  Status Reference() {
    FDM_RETURN_IF_ERROR(im_.ImportReferenceRow<Machine>(kMachines, doc_.machine, &Impl::LoadMachine,
                                                        &Impl::InsertMachine, Differs,
                                                        sum_.machine_added));
    FDM_RETURN_IF_ERROR(im_.ImportReferenceRow<Material>(kMaterials, doc_.material,
                                                         &Impl::LoadMaterial, &Impl::InsertMaterial,
                                                         Differs, sum_.material_added));
    FDM_RETURN_IF_ERROR(im_.ImportReferenceRow<Nozzle>(
        kNozzles, doc_.nozzle, &Impl::LoadNozzle, &Impl::InsertNozzle, Differs, sum_.nozzle_added));
    Result<Profile> stored = im_.LoadProfile(doc_.profile.name);
    if (!stored && stored.error().code() != StatusCode::kNotFound) return stored.error();
    if (!stored) {
      FDM_RETURN_IF_ERROR(im_.InsertProfile(doc_.profile, actor_));
      sum_.profile_added = true;
      FDM_ASSIGN_OR_RETURN(stored, im_.LoadProfile(doc_.profile.name));
    } else if (std::string d = Differs(doc_.profile, *stored); !d.empty()) {
      return Status::DataError("profile '" + doc_.profile.name +
                               "' in the file differs from the database's (" + d + ")");
    }
    profile_ = std::move(*stored);
    return Status::Ok();
  }

  // Runs and their measurements by uid; withdrawals in present runs too.
  Status Runs() {
    FDM_ASSIGN_OR_RETURN(Statement find_run,
                         im_.Prepare("SELECT r.id, p.name FROM calibration_runs r JOIN profiles p "
                                     "ON p.id = r.profile_id WHERE r.uid = ?"));
    for (const ExchangeRun& er : doc_.runs) {
      const CalibrationRun& run = er.run;
      find_run.Reset();
      find_run.Bind(1, run.uid);
      FDM_ASSIGN_OR_RETURN(const bool present, find_run.Step());
      if (present) {
        if (find_run.Text(1) != profile_.name) {
          return Status::DataError("run " + run.uid + " is in the database under profile '" +
                                   find_run.Text(1) + "'");
        }
        const int64_t id = find_run.Int(0);
        run_ids_[run.uid] = id;
        ++sum_.runs_skipped;
        FDM_RETURN_IF_ERROR(NewMeasurementsOfPresentRun(er, id));
        FDM_RETURN_IF_ERROR(Withdrawals(er, id));
        continue;
      }
      if (!Same(run.parameters.liquefier_c, profile_.liquefier_c) ||
          !Same(run.parameters.chamber_c, profile_.chamber_c) ||
          run.parameters.style != profile_.style) {
        return Status::DataError("run " + run.uid + " was made with " +
                                 FormatParameterSet(run.parameters) + ", which is not profile '" +
                                 profile_.name + "'s setting");
      }
      FDM_ASSIGN_OR_RETURN(const int64_t id, im_.InsertRun(run, profile_.id));
      run_ids_[run.uid] = id;
      FDM_RETURN_IF_ERROR(AddMeasurements(er, 0, id));
      FDM_RETURN_IF_ERROR(Withdrawals(er, id));
      ++sum_.runs_added;
    }
    return Status::Ok();
  }

  // Checks and inserts the file's measurements of `er` from `first` on into run `run_id`.
  Status AddMeasurements(const ExchangeRun& er, size_t first, int64_t run_id) {
    if (first >= er.measurements.size()) return Status::Ok();
    for (size_t i = first; i < er.measurements.size(); ++i) {
      Status s = CheckMeasurement(er.measurements[i], profile_.nozzle);
      if (!s.ok()) {
        return Status::DataError(
            fmt::format("run {}, measurement {}: {}", er.run.uid, i + 1, s.message()));
      }
    }
    const std::vector<Measurement> added(er.measurements.begin() + static_cast<ptrdiff_t>(first),
                                         er.measurements.end());
    FDM_ASSIGN_OR_RETURN(const std::vector<int64_t> ids,
                         im_.InsertMeasurements(run_id, added, actor_));
    sum_.measurements_added += static_cast<int>(ids.size());
    return Status::Ok();
  }

  // A run the database has: the measurements both hold must agree (they are append-only, so
  // they are in the same order), and those the file has beyond the stored ones are added.
  Status NewMeasurementsOfPresentRun(const ExchangeRun& er, int64_t run_id) {
    FDM_ASSIGN_OR_RETURN(const std::vector<Measurement> stored, im_.LoadMeasurements(run_id));
    for (size_t i = 0; i < std::min(stored.size(), er.measurements.size()); ++i) {
      if (!SameMeasurement(er.measurements[i], stored[i])) {
        return Status::DataError(fmt::format(
            "run {}, measurement {}: the file's measurement differs from the database's",
            er.run.uid, i + 1));
      }
    }
    return AddMeasurements(er, stored.size(), run_id);
  }

  // The file's withdrawals of run `run_id`, matched to its stored measurements by position.
  Status Withdrawals(const ExchangeRun& er, int64_t run_id) {
    bool any = false;
    for (const Measurement& m : er.measurements) any = any || m.withdrawal.has_value();
    if (!any) return Status::Ok();
    FDM_ASSIGN_OR_RETURN(const std::vector<Measurement> stored, im_.LoadMeasurements(run_id));
    for (size_t i = 0; i < er.measurements.size(); ++i) {
      const Measurement& m = er.measurements[i];
      if (!m.withdrawal) continue;
      if (i >= stored.size() || !SameMeasurement(m, stored[i])) {
        return Status::DataError(fmt::format(
            "run {}, measurement {}: the file withdraws a measurement the database does not "
            "hold in that place",
            er.run.uid, i + 1));
      }
      if (stored[i].withdrawal) continue;
      FDM_RETURN_IF_ERROR(im_.InsertWithdrawal(stored[i].id, *m.withdrawal));
      ++sum_.withdrawals_added;
    }
    return Status::Ok();
  }

  // Fits by uid; the runs they name must be in the file or the database.
  Status Fits() {
    FDM_ASSIGN_OR_RETURN(
        Statement find_run,
        im_.Prepare("SELECT id FROM calibration_runs WHERE uid = ? AND profile_id = ?"));
    find_run.Bind(2, profile_.id);
    FDM_ASSIGN_OR_RETURN(Statement find_fit,
                         im_.Prepare("SELECT f.id, p.name FROM flow_fits f JOIN profiles p ON "
                                     "p.id = f.profile_id WHERE f.uid = ?"));
    for (const FitRecord& fit : doc_.fits) {
      find_fit.Reset();
      find_fit.Bind(1, fit.uid);
      FDM_ASSIGN_OR_RETURN(const bool present, find_fit.Step());
      if (present) {
        if (find_fit.Text(1) != profile_.name) {
          return Status::DataError("fit " + fit.uid + " is in the database under profile '" +
                                   find_fit.Text(1) + "'");
        }
        ++sum_.fits_skipped;
        continue;
      }
      std::vector<int64_t> runs;
      for (const std::string& uid : fit.run_uids) {
        if (auto it = run_ids_.find(uid); it != run_ids_.end()) {
          runs.push_back(it->second);
          continue;
        }
        find_run.Reset();
        find_run.Bind(1, uid);
        FDM_ASSIGN_OR_RETURN(const bool found, find_run.Step());
        if (!found) {
          return Status::DataError("fit " + fit.uid + " names run " + uid +
                                   ", which is neither in the file nor in the database under "
                                   "this profile");
        }
        runs.push_back(find_run.Int(0));
      }
      for (const StoredCurve& c : fit.curves) {
        if (!Same(c.curve.head_speed_mm_per_s(), profile_.head_speed_mm_per_s)) {
          return Status::DataError("fit " + fit.uid +
                                   " assumes a head speed other than its profile's");
        }
      }
      FDM_RETURN_IF_ERROR(im_.InsertFit(fit, profile_.id, runs));
      ++sum_.fits_added;
    }
    return Status::Ok();
  }

  Impl& im_;
  const ExchangeDocument& doc_;
  std::string_view actor_;
  ImportSummary sum_;
  Profile profile_;
  std::map<std::string, int64_t> run_ids_;  // uid to row id
};

// Checks a document's own values; DataError naming the part.
Status CheckDocument(const ExchangeDocument& doc) {
  for (auto [what, s] : {std::pair<const char*, Status>{"machine", CheckMachine(doc.machine)},
                         {"material", CheckMaterial(doc.material)},
                         {"nozzle", CheckNozzle(doc.nozzle)},
                         {"profile", CheckProfile(doc.profile, doc.machine)}}) {
    if (!s.ok()) return Status::DataError(std::string(what) + ": " + s.message());
  }
  if (doc.profile.machine != doc.machine.name || doc.profile.material != doc.material.name ||
      doc.profile.nozzle != doc.nozzle.name) {
    return Status::DataError(
        "the profile names a machine, material or nozzle the file does not describe");
  }
  return Status::Ok();
}

}  // namespace

Result<ExchangeDocument> CalibrationDb::Export(std::string_view profile) {
  FDM_ASSIGN_OR_RETURN(Transaction tx, Transaction::Begin(impl_->db, Transaction::Kind::kDeferred));
  FDM_ASSIGN_OR_RETURN(const Profile p, impl_->LoadProfile(profile));
  ExchangeDocument doc;
  doc.machine = p.machine;
  doc.material = p.material;
  doc.nozzle = p.nozzle;
  doc.profile = {p.name,        p.machine.name, p.material.name,       p.nozzle.name,
                 p.liquefier_c, p.chamber_c,    p.head_speed_mm_per_s, p.style};
  FDM_ASSIGN_OR_RETURN(std::vector<CalibrationRun> runs, ListRuns(profile));
  for (CalibrationRun& run : runs) {
    FDM_ASSIGN_OR_RETURN(std::vector<Measurement> ms, impl_->LoadMeasurements(run.id));
    doc.runs.push_back({std::move(run), std::move(ms)});
  }
  FDM_ASSIGN_OR_RETURN(doc.fits, ListFits(profile));
  return doc;
}

Result<ImportSummary> CalibrationDb::Import(const ExchangeDocument& doc, std::string_view actor) {
  FDM_RETURN_IF_ERROR(impl_->RequireWritable());
  if (actor.empty()) return Status::InvalidArgument("an import needs an operator");
  FDM_RETURN_IF_ERROR(CheckDocument(doc));
  FDM_ASSIGN_OR_RETURN(Transaction tx,
                       Transaction::Begin(impl_->db, Transaction::Kind::kImmediate));
  Importer importer(*impl_, doc, actor);
  FDM_RETURN_IF_ERROR(importer.Run());
  FDM_RETURN_IF_ERROR(tx.Commit());
  return importer.summary();
}

}  // namespace fdm::calibdb
