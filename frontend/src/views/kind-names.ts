// The translated names of the road's kinds: a measurement's, a defect's, a repair's. A kind the
// catalogue does not list yet reads humanised.
import { MeasurementKindValues, type MeasurementKind } from "../contract.gen";
import { humanise } from "../format";
import { nameOf, t } from "../i18n";

export function kindName(kind: string): string {
  return (MeasurementKindValues as readonly string[]).includes(kind) ? t(`kind.${kind as MeasurementKind}`) : humanise(kind);
}

/** A defect's kind (`thin_coating`), as the rules name it. */
export function defectName(kind: string): string {
  return nameOf("defect", kind);
}

/** A repair's kind: `repair` or `replacement` (the words of the Defects tab's form). */
export function repairName(kind: string): string {
  return kind === "repair" || kind === "replacement" ? t(`defects.${kind}`) : humanise(kind);
}
