// SessionStatus.guidance_arrow -> a symbol. The kiosk and phone show the camera mirrored,
// so the person's own left is on the screen's left.
export function arrowSymbol(arrow) {
  switch (arrow) {
    case 1: return '◉';   // LOOK_AT_CAMERA
    case 2: return '←';   // TURN_LEFT
    case 3: return '→';   // TURN_RIGHT
    case 4: return '✓';   // HOLD_STILL
    case 5: return '★';   // DONE
    default: return '';
  }
}
