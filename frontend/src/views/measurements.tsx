// The archive's measurements of one session: filters, pages of 100 with "Load more", and
// the CSV of what the table shows. The worked example of a form and a paged list.
import { useEffect, useState } from "preact/hooks";
import { api, ApiError, query } from "../api";
import type { MeasurementRow, Verdict } from "../backend-types";
import { MeasurementKindValues, type RouteRef } from "../contract.gen";
import { formatNumber, formatRoadChainage, routeChainage } from "../format";
import { t, type MessageKey } from "../i18n";
import { unitText } from "./condition/strip-query";
import { kindName } from "./kind-names";
import { filtersOf, type MeasurementFilters } from "./measurement-filters";

const PAGE = 100;
const VERDICTS: Verdict[] = ["ok", "warning", "fail"];
const COLUMNS: MessageKey[] = [
  "measurements.post",
  "measurements.chainage",
  "measurements.kind",
  "measurements.value",
  "measurements.sensor",
  "measurements.quality",
  "measurements.verdict",
];

type Page = { data: MeasurementRow[]; next: string | null };

function verdictName(verdict: Verdict | null): string {
  return verdict ? t(`verdict.${verdict}`) : "—";
}

function Row({ m, route }: { m: MeasurementRow; route: RouteRef | null }) {
  return (
    <tr class={`verdict-${m.verdict ?? "none"}`}>
      <td>{m.post_number ?? "—"}</td>
      <td>{formatRoadChainage(routeChainage(m.chainage_m, route))}</td>
      <td>{kindName(m.kind)}</td>
      <td class="num">{formatNumber(m.value, 2, unitText(m.unit))}</td>
      <td data-field="sensor">{m.sensor}</td>
      <td class="num">{formatNumber(m.quality, 2)}</td>
      <td class={`verdict verdict-${m.verdict ?? "none"}`}>{verdictName(m.verdict)}</td>
    </tr>
  );
}

export function Measurements({ sessionId, route }: { sessionId: string; route: RouteRef | null }) {
  const base = `/api/sessions/${encodeURIComponent(sessionId)}`;
  const [applied, setApplied] = useState<Partial<MeasurementFilters>>({});
  const [rows, setRows] = useState<MeasurementRow[]>([]);
  const [next, setNext] = useState<string | null>(null);
  const [error, setError] = useState<string | null>(null);

  const load = async (filters: Partial<MeasurementFilters>, after: string | null) => {
    setError(null);
    setApplied(filters); // the CSV link downloads what the table shows
    try {
      const page = await api.get<Page>(`${base}/measurements${query({ ...filters, limit: PAGE, after })}`);
      setRows((shown) => (after ? [...shown, ...page.data] : page.data));
      setNext(page.next);
    } catch (err) {
      setError(err instanceof ApiError ? err.message : String(err));
    }
  };
  useEffect(() => void load({}, null), [sessionId]);

  const submit = (e: SubmitEvent) => {
    e.preventDefault();
    try {
      void load(filtersOf(e.currentTarget as HTMLFormElement, route), null);
    } catch (err) {
      setError((err as Error).message);
    }
  };

  return (
    <>
      <form class="filters" onSubmit={submit}>
        <select name="kind">
          <option value="">{t("measurements.anyKind")}</option>
          {MeasurementKindValues.map((k) => <option value={k}>{kindName(k)}</option>)}
        </select>
        <select name="verdict">
          <option value="">{t("measurements.anyVerdict")}</option>
          {VERDICTS.map((v) => <option value={v}>{verdictName(v)}</option>)}
        </select>
        <input name="chainage_min" placeholder={t("measurements.from")} size={9} />
        <input name="chainage_max" placeholder={t("measurements.to")} size={9} />
        <input name="post_min" type="number" min={0} placeholder={t("measurements.postMin")} style="width:6em" />
        <input name="post_max" type="number" min={0} placeholder={t("measurements.postMax")} style="width:6em" />
        <button type="submit">{t("measurements.filter")}</button>
        <a class="button" id="csv-link" href={`${base}/measurements.csv${query(applied)}`} download={`${sessionId}.csv`}>
          {t("measurements.csv")}
        </a>
      </form>
      {error && <p class="error">{error}</p>}
      <div class="scroll">
        <table class="grid">
          <thead>
            <tr>{COLUMNS.map((key) => <th>{t(key)}</th>)}</tr>
          </thead>
          <tbody>
            {rows.map((m) => <Row key={m.id} m={m} route={route} />)}
            {rows.length === 0 && (
              <tr class="empty">
                <td colSpan={COLUMNS.length}>{t("measurements.none")}</td>
              </tr>
            )}
          </tbody>
        </table>
      </div>
      {next && (
        <button type="button" onClick={() => void load(applied, next)}>
          {t("measurements.loadMore")}
        </button>
      )}
    </>
  );
}
