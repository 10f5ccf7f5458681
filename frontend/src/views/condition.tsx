// The condition strip of a highway stretch: the latest inspection's readings along road
// chainage with the rules' limit lines (uPlot), the worst assets ranked (optionally only
// those failing within N months), and a clicked asset's history across inspections.
import { useState } from "preact/hooks";
import { api, ApiError, query } from "../api";
import { formatChainage, formatNumber } from "../format";
import { t, type MessageKey } from "../i18n";
import type { ConditionStrip, RankedAsset } from "../office-types";
import { AssetHistory } from "./condition/asset-history";
import { StripChart } from "./condition/strip-chart";
import { dateText, lossText, stripQueryOf } from "./condition/strip-query";
import { kindName } from "./kind-names";
import { EmptyRow, fieldsOf, HeaderRow } from "./paged-list";

const WORST_COLUMNS: MessageKey[] = [
  "condition.chainage",
  "condition.kind",
  "condition.latestWorst",
  "condition.limitCol",
  "condition.loss",
  "condition.fails",
];

function WorstRow(props: { a: RankedAsset; unit: string; selected: boolean; pick: (id: number) => void }) {
  const { a, selected, pick } = props;
  const trend = { status: a.trend_status ?? "", loss_per_year: a.loss_per_year, uncertainty_per_year: a.uncertainty_per_year };
  const loss = lossText(trend, props.unit);
  return (
    <tr
      class={`clickable${selected ? " selected" : ""}${a.failing_now ? " verdict-fail" : ""}`}
      data-asset={a.asset_id}
      data-kind={a.kind}
      onClick={() => pick(a.asset_id)}
    >
      <td>{formatChainage(a.chainage_m)}</td>
      <td>{kindName(a.kind)}</td>
      <td class="num">{formatNumber(a.latest_worst, 2)}</td>
      <td>{`${a.limit.severity} ${a.limit.threshold}`}</td>
      <td data-field="loss">{loss ?? t("condition.notEnough")}</td>
      <td data-field="fails">{a.failing_now ? t("condition.failingNow") : dateText(a.fails_at)}</td>
    </tr>
  );
}

function unitOf(strip: ConditionStrip, kind: string): string {
  return strip.series.find((s) => s.kind === kind)?.unit ?? "";
}

export function ConditionView() {
  const [strip, setStrip] = useState<ConditionStrip | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [asset, setAsset] = useState<number | null>(null);

  const submit = async (e: SubmitEvent) => {
    e.preventDefault();
    setError(null);
    try {
      const q = stripQueryOf(fieldsOf(e.currentTarget as HTMLFormElement));
      setStrip(await api.get<ConditionStrip>(`/api/condition/strip${query({ ...q, worst: 50 })}`));
      setAsset(null);
    } catch (err) {
      setError(err instanceof ApiError || err instanceof RangeError ? err.message : String(err));
    }
  };

  return (
    <>
      <section class="panel">
        <h2>{t("condition.title")}</h2>
        <form class="filters" id="condition-form" onSubmit={(e) => void submit(e)}>
          <input name="highway" placeholder={t("condition.highway")} size={6} />
          <select name="direction">
            <option value="up">{t("condition.up")}</option>
            <option value="down">{t("condition.down")}</option>
          </select>
          <input name="chainage_min" placeholder={t("condition.from")} size={9} />
          <input name="chainage_max" placeholder={t("condition.to")} size={9} />
          <label>
            {t("condition.failsWithin")} <input name="fails_within_months" type="number" min={0} max={600} style="width:5em" />
          </label>
          <button type="submit">{t("condition.show")}</button>
        </form>
        {error && <p class="error">{error}</p>}
        {strip && (
          <p class="muted" id="condition-summary">
            {strip.session_id
              ? t("condition.summary", { session: strip.session_id, date: dateText(strip.session_started_at), assets: strip.assets })
              : t("condition.noSession")}
          </p>
        )}
        <div id="condition-strip">{strip?.series.map((s) => <StripChart key={s.kind} series={s} />)}</div>
      </section>
      {strip && (
        <div class="condition-lower">
          <section class="panel">
            <h2>{t("condition.worst")}</h2>
            {strip.ranked > strip.worst.length && (
              <p class="muted" id="condition-worst-cut">
                {t("condition.worstCut", { shown: strip.worst.length, ranked: strip.ranked })}
              </p>
            )}
            <div class="scroll">
              <table class="grid" id="condition-worst">
                <HeaderRow keys={WORST_COLUMNS} />
                <tbody>
                  {strip.worst.map((a) => (
                    <WorstRow key={`${a.asset_id}-${a.kind}`} a={a} unit={unitOf(strip, a.kind)} selected={a.asset_id === asset} pick={setAsset} />
                  ))}
                  {strip.worst.length === 0 && <EmptyRow columns={WORST_COLUMNS.length} text={t("condition.noneFailing")} />}
                </tbody>
              </table>
            </div>
          </section>
          <section class="panel">{asset === null ? <p class="empty">{t("condition.pick")}</p> : <AssetHistory key={asset} assetId={asset} />}</section>
        </div>
      )}
    </>
  );
}
