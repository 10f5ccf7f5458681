// One kind of reading along road chainage with its rules' limit lines, on uPlot.
import { useMemo } from "preact/hooks";
import { formatChainage } from "../../format";
import { language, nameOf, t } from "../../i18n";
import type { StripSeries } from "../../office-types";
import { UPlotChart, type PlotData, type PlotOptions } from "../../uplot-chart";
import { kindName } from "../kind-names";
import { stripColumns, unitText } from "./strip-query";

const LIMIT_COLOURS: Record<string, string> = { fail: "#c0392b", warning: "#d68910" };

function options(series: StripSeries): PlotOptions {
  const unit = unitText(series.unit);
  return {
    title: `${kindName(series.kind)} (${unit})`,
    scales: { x: { time: false } },
    axes: [
      { values: (_u, ticks) => ticks.map((v) => formatChainage(v)), size: 40 },
      { label: unit, size: 60 },
    ],
    series: [
      { label: t("condition.chainage"), value: (_u, v) => formatChainage(v) },
      {
        label: t("condition.reading"),
        stroke: "#1f5fa8",
        width: 0,
        points: { show: true, size: 5, fill: "#1f5fa8" },
      },
      ...series.limits.map((l) => ({
        label: t("condition.limit", { severity: nameOf("verdict", l.severity), threshold: `${l.threshold} ${unit}` }),
        stroke: LIMIT_COLOURS[l.severity] ?? "#44505c",
        dash: [6, 4],
        width: 1.5,
        points: { show: false },
      })),
    ],
  };
}

export function StripChart({ series }: { series: StripSeries }) {
  // Rebuilt in the page's language when it changes (uPlot draws its labels once).
  const opts = useMemo(() => options(series), [series, language()]);
  const data = useMemo(() => stripColumns(series) as unknown as PlotData, [series]);
  return (
    <figure class="strip-chart" data-strip-kind={series.kind} data-limits={series.limits.length} data-points={series.points.length}>
      <UPlotChart options={opts} data={data} height={190} />
    </figure>
  );
}
