// The condition strip of a highway stretch: the latest inspection's readings along road
// chainage with the rules' limit lines (uPlot), the worst assets ranked (optionally only
// those failing within N months), and a clicked asset's history across inspections. It opens
// on the stretch last asked for in this browser, else on the console's default: where the
// fleet's robots inspect now or last did, else the archive's newest inspection.
import { useEffect, useState } from "preact/hooks";
import { api, ApiError, query } from "../api";
import { formatChainage, formatNumber } from "../format";
import { nameOf, t, type MessageKey } from "../i18n";
import type { ConditionStrip, RankedAsset } from "../office-types";
import { AssetHistory } from "./condition/asset-history";
import { StripChart } from "./condition/strip-chart";
import { dateText, lossText, stripQueryOf } from "./condition/strip-query";
import { chooseStretch, chosenStretch, fieldsOfStretch, type DefaultStretch, type StretchFields } from "./condition/stretch-choice";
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
      <td>{`${nameOf("verdict", a.limit.severity)} ${a.limit.threshold}`}</td>
      <td data-field="loss">{loss ?? t("condition.notEnough")}</td>
      <td data-field="fails">{a.failing_now ? t("condition.failingNow") : dateText(a.fails_at)}</td>
    </tr>
  );
}

function unitOf(strip: ConditionStrip, kind: string): string {
  return strip.series.find((s) => s.kind === kind)?.unit ?? "";
}

function originText(d: DefaultStretch): string {
  return t(`condition.origin.${d.source}`, { robot: d.robot_id, session: d.session_id });
}

export function ConditionView() {
  const [fields, setFields] = useState<StretchFields>(() => chosenStretch() ?? { direction: "up" });
  const [origin, setOrigin] = useState<DefaultStretch | null>(null);
  const [strip, setStrip] = useState<ConditionStrip | null>(null);
  const [error, setError] = useState<string | null>(null);
  const [asset, setAsset] = useState<number | null>(null);

  const show = async (shown: StretchFields) => {
    setError(null);
    try {
      const q = stripQueryOf(shown);
      setStrip(await api.get<ConditionStrip>(`/api/condition/strip${query({ ...q, worst: 50 })}`));
      setAsset(null);
      return true;
    } catch (err) {
      setError(err instanceof ApiError || err instanceof RangeError ? err.message : String(err));
      return false;
    }
  };

  // The stretch chosen before, or the console's default; the form stays the person's to change.
  useEffect(() => {
    if (chosenStretch()) {
      void show(fields);
      return;
    }
    api
      .get<{ stretch: DefaultStretch | null }>("/api/condition/default-stretch")
      .then(({ stretch }) => {
        if (!stretch) return;
        const opened = fieldsOfStretch(stretch);
        setFields(opened);
        setOrigin(stretch);
        void show(opened);
      })
      .catch((err) => setError(err instanceof ApiError ? err.message : String(err)));
  }, []);

  const submit = async (e: SubmitEvent) => {
    e.preventDefault();
    const typed = fieldsOf(e.currentTarget as HTMLFormElement);
    setFields(typed);
    if (await show(typed)) {
      chooseStretch(typed);
      setOrigin(null);
    }
  };
  const edit = (e: Event) => {
    const input = e.currentTarget as HTMLInputElement | HTMLSelectElement;
    setFields((now) => ({ ...now, [input.name]: input.value }));
  };
  const value = (name: string) => fields[name] ?? "";

  return (
    <>
      <section class="panel">
        <h2>{t("condition.title")}</h2>
        <form class="filters" id="condition-form" onSubmit={(e) => void submit(e)}>
          <input name="highway" placeholder={t("condition.highway")} size={6} value={value("highway")} onInput={edit} />
          <select name="direction" value={value("direction") || "up"} onChange={edit}>
            <option value="up">{t("condition.up")}</option>
            <option value="down">{t("condition.down")}</option>
          </select>
          <input name="chainage_min" placeholder={t("condition.from")} size={9} value={value("chainage_min")} onInput={edit} />
          <input name="chainage_max" placeholder={t("condition.to")} size={9} value={value("chainage_max")} onInput={edit} />
          <label>
            {t("condition.failsWithin")} <input
              name="fails_within_months"
              type="number"
              min={0}
              max={600}
              style="width:5em"
              value={value("fails_within_months")}
              onInput={edit}
            />
          </label>
          <button type="submit">{t("condition.show")}</button>
        </form>
        {error && <p class="error">{error}</p>}
        {origin && (
          <p class="muted" id="condition-origin" data-source={origin.source}>
            {originText(origin)}
          </p>
        )}
        {strip && (
          <p class="muted" id="condition-summary">
            {strip.session_id
              ? t("condition.summary", { session: strip.session_id, date: dateText(strip.session_started_at), assets: strip.assets })
              : t("condition.noSession")}
          </p>
        )}
        <div id="condition-strip">
          {strip?.series.map((s) => (
            <StripChart key={s.kind} series={s} stretch={[strip.chainage_min_m, strip.chainage_max_m]} />
          ))}
        </div>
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
