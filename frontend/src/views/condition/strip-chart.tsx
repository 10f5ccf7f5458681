// One kind of reading along road chainage with its rules' limit lines, on uPlot.
import { useMemo } from "preact/hooks";
import { formatChainage } from "../../format";
import { language, nameOf, t } from "../../i18n";
import type { StripSeries } from "../../office-types";
import { UPlotChart, type PlotData, type PlotOptions } from "../../uplot-chart";
import { kindName } from "../kind-names";
import { stripColumns, unitText } from "./strip-query";

const LIMIT_COLOURS: Record<string, string> = { fail: "#c0392b", warning: "#d68910" };
/** Chainage ticks in whole metres, spaced for labels like `K12+350` (uPlot would put one
 * every half metre on a short stretch, each label over the next). */
const CHAINAGE_STEPS_M = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000];
const CHAINAGE_LABEL_PX = 90;

function options(series: StripSeries, stretch: [number, number]): PlotOptions {
  const unit = unitText(series.unit);
  return {
    title: `${kindName(series.kind)} (${unit})`,
    // The stretch asked for, end to end, so that a part without readings shows as a gap.
    scales: { x: { time: false, range: () => stretch } },
    axes: [
      {
        values: (_u, ticks) => ticks.map((v) => formatChainage(v)),
        size: 40,
        space: CHAINAGE_LABEL_PX,
        incrs: CHAINAGE_STEPS_M,
      },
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

export function StripChart({ series, stretch }: { series: StripSeries; stretch: [number, number] }) {
  // Rebuilt in the page's language when it changes (uPlot draws its labels once).
  const opts = useMemo(() => options(series, stretch), [series, stretch[0], stretch[1], language()]);
  const data = useMemo(() => stripColumns(series, stretch) as unknown as PlotData, [series, stretch[0], stretch[1]]);
  return (
    <figure class="strip-chart" data-strip-kind={series.kind} data-limits={series.limits.length} data-points={series.points.length}>
      <UPlotChart options={opts} data={data} height={190} />
    </figure>
  );
}
