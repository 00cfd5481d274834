"""A websocket client of a viser page, as a browser is one: it learns the controls, sets them."""

import time

import msgspec
import websockets.sync.client
import zstandard

VISER_PROTOCOL = 'viser-v1.1.1'


class ViserClient:
    """Connected to the viser server at ``url``; knows each control's uuid by kind and label."""

    def __init__(self, url):
        self.socket = websockets.sync.client.connect(
            url.replace('http', 'ws'), subprotocols=[VISER_PROTOCOL], max_size=None)
        self.controls, self.buttons = [], []
        self.labelled = {}  # label: the uuids of the controls so labelled, in creation order
        self.sliders = {}  # label: uuid of a slider
        self.values = {}  # uuid: the value the page was last told
        # viser counts a client as connected, and runs callbacks for what it sends, only
        # once its camera is known: a browser's first message.
        self.send({'type': 'ViewerCameraMessage', 'wxyz': [1.0, 0.0, 0.0, 0.0],
                   'position': [3.0, 3.0, 3.0], 'fov': 1.0, 'near': 0.01, 'far': 100.0,
                   'image_height': 900, 'image_width': 1400, 'look_at': [0.0, 0.0, 0.0],
                   'up_direction': [0.0, 0.0, 1.0]})

    def read(self, seconds):
        """Read what the server sends for ``seconds``: learn every control and its value."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            try:
                raw = self.socket.recv(timeout=0.1)
            except TimeoutError:
                continue
            size = int.from_bytes(raw[8:16], 'little')
            inner = zstandard.ZstdDecompressor().decompress(raw[16:16 + size])
            for message in msgspec.msgpack.decode(inner)['messages']:
                self._learn(message)

    def _learn(self, message):
        kind = message.get('type', '')
        if kind == 'GuiUpdateMessage' and 'value' in message['updates']:
            self.values[message['uuid']] = message['updates']['value']
        elif kind == 'GuiRemoveMessage':
            for uuids in self.labelled.values():
                if message['uuid'] in uuids:
                    uuids.remove(message['uuid'])
        elif kind.startswith('Gui') and kind.endswith('Message') and 'uuid' in message:
            uuid = message['uuid']
            (self.buttons if kind == 'GuiButtonMessage' else self.controls).append(uuid)
            label = message.get('props', {}).get('label')
            self.labelled.setdefault(label, []).append(uuid)
            if 'value' in message:
                self.values[uuid] = message['value']
            if kind == 'GuiSliderMessage':
                self.sliders[label] = uuid

    def set_value(self, uuid, value):
        """Set control ``uuid`` to ``value``, as a person's edit does."""
        self.send({'type': 'GuiUpdateMessage', 'uuid': uuid, 'updates': {'value': value}})

    def send(self, message):
        self.socket.send(msgspec.msgpack.encode(message))

    def close(self):
        self.socket.close()
