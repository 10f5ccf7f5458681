// Defects as things: one asset failing one rule, along the road. Filter and page them by
// highway, chainage, rule, severity and state; an operator acknowledges one once (with a
// note, as the signed-in person) and records its repair. Viewers see no action (403 anyway).
import { useState } from "preact/hooks";
import { api, ApiError } from "../api";
import { may } from "../auth";
import type { DefectRow } from "../backend-types";
import { formatChainage, formatNumber } from "../format";
import { nameOf, t, type MessageKey } from "../i18n";
import { dateText, unitText } from "./condition/strip-query";
import { defectFiltersOf } from "./defect-filters";
import { defectName, kindName } from "./kind-names";
import { EmptyRow, fieldsOf, HeaderRow, usePagedList } from "./paged-list";

const PAGE = 50;
const STATES = ["open", "acknowledged", "repaired", "closed"] as const;
const COLUMNS: MessageKey[] = [
  "defects.asset",
  "defects.chainage",
  "defects.defect",
  "defects.rule",
  "defects.severity",
  "defects.worst",
  "defects.readings",
  "defects.state",
  "defects.acknowledged",
  "defects.actions",
];

function message(err: unknown): string {
  return err instanceof ApiError || err instanceof RangeError ? err.message : String(err);
}

function Actions({ d, update }: { d: DefectRow; update: (row: DefectRow) => void }) {
  const [error, setError] = useState<string | null>(null);
  if (!may("operator")) return null;
  const post = async (path: string, body: Record<string, string>) => {
    setError(null);
    try {
      update(await api.post<DefectRow>(`/api/defects/${d.id}/${path}`, body));
    } catch (err) {
      setError(message(err));
    }
  };
  const form = (e: SubmitEvent) => {
    e.preventDefault();
    return fieldsOf(e.currentTarget as HTMLFormElement);
  };
  const ended = d.state === "repaired" || d.state === "closed";
  return (
    <>
      {!d.acknowledged_by && !ended && (
        <form class="inline" data-action="acknowledge" onSubmit={(e) => void post("acknowledge", { note: form(e).note })}>
          <input name="note" placeholder={t("defects.note")} size={12} maxLength={500} />
          <button type="submit" data-defect={d.id}>{t("defects.acknowledge")}</button>
        </form>
      )}
      {!ended && (
        <form class="inline" data-action="repair" onSubmit={(e) => void post("repair", form(e))}>
          <select name="kind">
            <option value="repair">{t("defects.repair")}</option>
            <option value="replacement">{t("defects.replacement")}</option>
          </select>
          <input name="note" placeholder={t("defects.note")} size={10} maxLength={500} />
          <button type="submit">{t("defects.record")}</button>
        </form>
      )}
      {error && <span class="error">{error}</span>}
    </>
  );
}

function Row({ d, update }: { d: DefectRow; update: (row: DefectRow) => void }) {
  const unit = unitText(d.unit);
  return (
    <tr data-defect-id={d.id} data-state={d.state} class={d.severity === "fail" ? "verdict-fail" : "verdict-warning"}>
      <td>{`${nameOf("asset", d.asset_kind)} #${d.asset_id}`}</td>
      <td>{`${d.highway_code} ${nameOf("direction", d.direction)} ${formatChainage(d.chainage_m)}`}</td>
      <td data-field="defect" data-kind={d.kind} title={kindName(d.measurement_kind)}>
        {defectName(d.kind)}
      </td>
      <td data-field="rule">{d.rule_id}</td>
      <td data-field="severity">{nameOf("verdict", d.severity)}</td>
      <td class="num">{`${formatNumber(d.worst_value, 2, unit)} / ${formatNumber(d.threshold, 2)}`}</td>
      <td class="num">{d.readings}</td>
      <td data-field="state">
        <span class={`state state-${d.state}`}>{t(`defects.state.${d.state as (typeof STATES)[number]}`)}</span>
        {!!d.reopened_count && <small>{t("defects.reopened", { count: d.reopened_count })}</small>}
      </td>
      <td data-field="acknowledged">
        {d.acknowledged_by
          ? t("defects.ackedBy", { person: d.acknowledged_by, date: dateText(d.acknowledged_at), note: d.acknowledged_note || "—" })
          : "—"}
      </td>
      <td>
        <Actions d={d} update={update} />
      </td>
    </tr>
  );
}

export function DefectsView() {
  const list = usePagedList<DefectRow>("/api/defects", "after", PAGE);
  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    try {
      void list.load(defectFiltersOf(fieldsOf(e.currentTarget as HTMLFormElement)));
    } catch (err) {
      list.setError(message(err));
    }
  };
  const update = (row: DefectRow) => list.setRows((shown) => shown.map((r) => (r.id === row.id ? row : r)));

  return (
    <section class="panel">
      <h2>{t("defects.title")}</h2>
      <form class="filters" id="defects-form" onSubmit={submit}>
        <input name="highway" placeholder={t("condition.highway")} size={6} />
        <select name="direction">
          <option value="">{t("defects.anyDirection")}</option>
          <option value="up">{t("condition.up")}</option>
          <option value="down">{t("condition.down")}</option>
        </select>
        <input name="chainage_min" placeholder={t("condition.from")} size={9} />
        <input name="chainage_max" placeholder={t("condition.to")} size={9} />
        <input name="rule_id" placeholder={t("defects.rule")} size={12} />
        <select name="severity">
          <option value="">{t("defects.anySeverity")}</option>
          <option value="warning">{t("verdict.warning")}</option>
          <option value="fail">{t("verdict.fail")}</option>
        </select>
        <select name="state">
          <option value="">{t("defects.anyState")}</option>
          {STATES.map((s) => <option value={s}>{t(`defects.state.${s}`)}</option>)}
        </select>
        <button type="submit">{t("measurements.filter")}</button>
      </form>
      {list.error && <p class="error">{list.error}</p>}
      <div class="scroll">
        <table class="grid" id="defects-table">
          <HeaderRow keys={COLUMNS} />
          <tbody>
            {list.rows.map((d) => <Row key={d.id} d={d} update={update} />)}
            {list.rows.length === 0 && <EmptyRow columns={COLUMNS.length} text={t("defects.none")} />}
          </tbody>
        </table>
      </div>
      {list.next && (
        <button type="button" id="defects-more" onClick={() => void list.more()}>
          {t("measurements.loadMore")}
        </button>
      )}
    </section>
  );
}
