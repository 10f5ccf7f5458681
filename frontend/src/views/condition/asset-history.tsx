// One asset's condition over time: per inspection and kind its mean (and extremes), the loss
// rate with its uncertainty or why there is none, and when it is projected to cross a limit.
import { useEffect, useState } from "preact/hooks";
import { api, ApiError } from "../../api";
import { formatChainage, formatNumber } from "../../format";
import { nameOf, t, type MessageKey } from "../../i18n";
import type { AssetDetail, KindHistory } from "../../office-types";
import { kindName } from "../kind-names";
import { HeaderRow } from "../paged-list";
import { dateText, lossText, reasonText, unitText } from "./strip-query";

const COLUMNS: MessageKey[] = ["condition.inspected", "condition.session", "condition.mean", "condition.range", "condition.readings"];

function Kind({ history }: { history: KindHistory }) {
  const unit = unitText(history.unit);
  const trend = history.trend;
  const loss = trend && lossText(trend, history.unit);
  return (
    <section class="asset-kind" data-kind={history.kind}>
      <h4>{kindName(history.kind)}</h4>
      {trend && (
        <p class="trend" data-field="trend" data-status={trend.status}>
          {loss ? t("condition.lossRate", { rate: loss }) : t("condition.notEnoughData", { reason: reasonText(trend, history.unit) })}
        </p>
      )}
      {history.crossings.map((c) => (
        <p class="crossing" data-field="crossing" data-rule={c.limit.rule_id}>
          {t("condition.crossing", {
            severity: nameOf("verdict", c.limit.severity),
            threshold: `${c.limit.threshold} ${unit}`,
            date: c.projected_at ? dateText(c.projected_at) : t("condition.noProjection"),
          })}
        </p>
      ))}
      <table class="grid">
        <HeaderRow keys={COLUMNS} />
        <tbody>
          {history.points.map((p) => (
            <tr key={p.session_id} data-session={p.session_id}>
              <td>{dateText(p.t)}</td>
              <td>{p.session_id}</td>
              <td class="num">{formatNumber(p.mean, 2, unit)}</td>
              <td class="num">{`${formatNumber(p.minimum, 2)} – ${formatNumber(p.maximum, 2)}`}</td>
              <td class="num">{p.n}</td>
            </tr>
          ))}
        </tbody>
      </table>
    </section>
  );
}

export function AssetHistory({ assetId }: { assetId: number }) {
  const [asset, setAsset] = useState<AssetDetail | null>(null);
  const [error, setError] = useState<string | null>(null);
  useEffect(() => {
    api.get<AssetDetail>(`/api/assets/${assetId}`).then(setAsset, (err) => setError(err instanceof ApiError ? err.message : String(err)));
  }, [assetId]);
  if (error) return <p class="error">{error}</p>;
  if (!asset) return <p class="empty">{t("condition.loading")}</p>;
  // The kinds that wear away (a trend) first: plate and zinc are what the history is for.
  const kinds = [...asset.history].sort((a, b) => Number(!!b.trend) - Number(!!a.trend));
  return (
    <div id="asset-history" data-asset={asset.id}>
      <h3>
        {t("condition.assetTitle", {
          kind: nameOf("asset", asset.kind),
          highway: asset.highway_code,
          direction: nameOf("direction", asset.direction),
          chainage: formatChainage(asset.chainage_m),
        })}
      </h3>
      {asset.history_since && <p class="muted">{t("condition.since", { date: dateText(asset.history_since) })}</p>}
      {kinds.map((k) => <Kind key={k.kind} history={k} />)}
      {kinds.length === 0 && <p class="empty">{t("condition.noHistory")}</p>}
    </div>
  );
}
