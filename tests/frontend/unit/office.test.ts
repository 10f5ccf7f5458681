// Unit tests of the office tabs' logic without DOM: forms read into queries, the strip laid
// out for uPlot, the loss rate's words (run by `npm test` in frontend/).
import assert from "node:assert/strict";
import { test } from "node:test";
import { actionFiltersOf, auditFiltersOf } from "../../../frontend/src/views/audit-filters.ts";
import { lossText, reasonText, stripColumns, stripQueryOf } from "../../../frontend/src/views/condition/strip-query.ts";
import { defectFiltersOf } from "../../../frontend/src/views/defect-filters.ts";

const STRETCH = { highway: " G30 ", direction: "up", chainage_min: "K12+000", chainage_max: "17000" };

test("the strip's form becomes its query in metres of road chainage", () => {
  assert.deepEqual(stripQueryOf({ ...STRETCH, fails_within_months: "" }), {
    highway: "G30",
    direction: "up",
    chainage_min: 12000,
    chainage_max: 17000,
    fails_within_months: null,
  });
  assert.equal(stripQueryOf({ ...STRETCH, fails_within_months: "6" }).fails_within_months, 6);
});

test("the strip's form refuses what it cannot send, naming the field", () => {
  assert.throws(() => stripQueryOf({ ...STRETCH, highway: "" }), /^RangeError: highway/);
  assert.throws(() => stripQueryOf({ ...STRETCH, chainage_max: "K12+1000" }), /^RangeError: chainage_max: metres after \+/);
  assert.throws(() => stripQueryOf({ ...STRETCH, chainage_max: "K11+000" }), /chainage_max must be beyond chainage_min \(12000 m\)/);
  assert.throws(() => stripQueryOf({ ...STRETCH, direction: "left" }), /direction must be up or down/);
  assert.throws(() => stripQueryOf({ ...STRETCH, fails_within_months: "-1" }), /fails_within_months must be 0 to 600/);
});

test("the strip's columns are chainage, the readings, then one flat line per limit", () => {
  const series = {
    kind: "coating_thickness",
    unit: "um",
    limits: [
      { rule_id: "zinc-fail", severity: "fail", test: "min", threshold: 61 },
      { rule_id: "zinc-warn", severity: "warning", test: "min", threshold: 70 },
    ],
    points: [
      { asset_id: 2, chainage_m: 1212, n: 1, mean: 80, minimum: 80, maximum: 80 },
      { asset_id: 1, chainage_m: 1208, n: 1, mean: 60, minimum: 60, maximum: 60 },
    ],
  };
  assert.deepEqual(stripColumns(series), [
    [1208, 1212],
    [60, 80],
    [61, 61],
    [70, 70],
  ]);
});

test("over a stretch, the limit lines run end to end and the ends carry no reading", () => {
  const series = {
    kind: "plate_thickness",
    unit: "mm",
    limits: [{ rule_id: "plate-fail", severity: "fail", test: "below", threshold: 3.6 }],
    points: [{ asset_id: 1, chainage_m: 1208, n: 1, mean: 4.1, minimum: 4.1, maximum: 4.1 }],
  };
  assert.deepEqual(stripColumns(series, [1000, 1400]), [
    [1000, 1208, 1400],
    [null, 4.1, null],
    [3.6, 3.6, 3.6],
  ]);
});

test("a loss rate reads with its uncertainty, and not at all without enough data", () => {
  assert.equal(lossText({ status: "ok", loss_per_year: 10, uncertainty_per_year: 1.234 }, "um"), "10.00 ± 1.23 µm/yr");
  assert.equal(lossText({ status: "not enough data", loss_per_year: null, uncertainty_per_year: null }, "um"), null);
  // A rate computed but flagged (its uncertainty exceeds it) is not shown as a rate.
  assert.equal(lossText({ status: "not enough data", loss_per_year: 0.5, uncertainty_per_year: 2 }, "mm"), null);
});

test("a trend without a rate says why from its code, else in the console's words", () => {
  const few = { reason: "2 inspection(s); a rate needs at least 3", reason_code: "too_few_inspections", reason_params: { inspections: 2, needed: 3 } };
  assert.equal(reasonText(few, "um"), "2 inspection(s); a rate needs at least 3");
  const uncertain = { reason: "…", reason_code: "uncertain", reason_params: { uncertainty_per_year: 1.5, rate_per_year: -0.5 } };
  assert.equal(reasonText(uncertain, "um"), "the uncertainty (1.50 µm a year) is as large as the rate (-0.50 µm a year)");
  // A code this dashboard does not know yet, or an older console without codes: its words.
  assert.equal(reasonText({ reason: "a new reason", reason_code: "newer_code", reason_params: {} }, "mm"), "a new reason");
  assert.equal(reasonText({ reason: "the readings do not change", reason_code: null, reason_params: {} }, "mm"), "the readings do not change");
});

test("defect filters take stakes or metres and refuse a range that runs backwards", () => {
  const f = defectFiltersOf({ highway: "G30", chainage_min: "K1+200", chainage_max: "1400", state: "open" });
  assert.deepEqual([f.highway, f.chainage_min, f.chainage_max, f.state, f.rule_id], ["G30", "1200", "1400", "open", ""]);
  assert.throws(() => defectFiltersOf({ chainage_min: "1400", chainage_max: "1200" }), /chainage_max must not be before/);
  assert.throws(() => defectFiltersOf({ chainage_min: "twelve" }), /^RangeError: chainage_min: chainage must look like/);
});

test("audit times are sent as instants, and an empty or backwards window is refused", () => {
  const f = auditFiltersOf({ person: " li ", since: "2026-12-18T10:00:00Z", until: "" });
  assert.deepEqual([f.person, f.since, f.until], ["li", "2026-12-18T10:00:00.000Z", ""]);
  assert.throws(() => auditFiltersOf({ since: "yesterday" }), /since must be a date and time/);
  assert.throws(() => auditFiltersOf({ since: "2026-12-18T10:00:00Z", until: "2026-12-18T09:00:00Z" }), /until must be after since/);
});

test("the people's actions form becomes its query: account, action, outcome, instants", () => {
  const f = actionFiltersOf({ account: " li ", action: "sign_in", outcome: "refused", since: "2026-12-18T10:00:00Z" });
  assert.deepEqual(f, { account: "li", action: "sign_in", outcome: "refused", since: "2026-12-18T10:00:00.000Z", until: "" });
  assert.throws(() => actionFiltersOf({ until: "soon" }), /until must be a date and time/);
  assert.throws(() => actionFiltersOf({ since: "2026-12-18T10:00:00Z", until: "2026-12-18T10:00:00Z" }), /until must be after since/);
});
