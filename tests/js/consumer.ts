// A sample consumer of the package's typings: `tsc --noEmit -p tests/js` must accept it.
import init, * as eco from "../../pkg/ecodrive.js";

export async function main(): Promise<number> {
  await init();
  const cases: eco.Case[] = eco.cases();
  const truck = cases.find((c) => c.id === "truckA");
  if (!truck) throw new Error("no truck case");
  const length: number = truck.route.x[truck.route.x.length - 1];
  const v: string = eco.version();
  try {
    eco.cases();
  } catch (e) {
    const err = e as eco.EcodriveError;
    const code: eco.ErrorCode = err.code;
    return code.length;
  }
  return length + v.length;
}
